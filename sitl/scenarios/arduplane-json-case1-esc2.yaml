# The companion (preset case1-esc2, small gradient gain as in arduplane-plane-case1-esc2)
# flies real ArduPlane SITL in GUIDED over its SERIAL1, and ArduPlane flies the project's
# JSBSim albatross in the paper's logistic shear through ArduPilot's JSON physics backend
# (`python -m sitl bridge --json`, sitl/arduplane/albatross.parm). The glider starts in the
# air on a tow, 30 m up at 16 m/s heading North (into the wind: the EKF's ground course is
# its heading), is released once ArduPlane's EKF uses GPS, then GUIDED. See docs/arduplane.md.
description: companion flying real ArduPlane, which flies the JSON (JSBSim) albatross in the shear, 15 s GUIDED
case: 1
plant: jsbsim
initial: {x: 0.0, y: 0.0, z: 30.0, V: 16.0, gamma: 0.0, psi: 1.5707963267948966}
vehicle: {kind: arduplane, model: json, speedup: 100.0, after_s: 4.0, bring_up_timeout_s: 60.0}
companion:
  preset: case1-esc2
  config: {esc2: {k2: 0.1}}
duration_s: 15.0
link_rate_hz: 50.0
timeouts: {startup_s: 30.0, stall_s: 10.0, stop_s: 5.0}
criteria:
  not_ditched: true
  min_altitude_m: 5.0
