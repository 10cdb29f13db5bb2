# The soaring controller (preset soar-real-sensors: its wind from the wind triangle, not
# ArduPlane's lagging WIND) flies real ArduPlane SITL in GUIDED, and ArduPlane flies the
# project's JSBSim albatross in the logistic shear of `default` (W0 7.8, layer at 5 m)
# through ArduPilot's JSON backend. The companion also commands pitch to hold the soaring
# vehicle's CL schedule (setpoint.pitch, companion/pitch.py; without it TECS flies pitch
# for AIRSPEED_CRUISE). The tow is 18 m up at 16 m/s heading North (into the wind: the EKF's
# ground course is its heading; docs/arduplane.md), not the law's level start at 8 m heading
# West: the seconds between the release and the companion's first setpoint are flown by
# ArduPlane alone. See docs/arduplane.md, "Soaring through ArduPlane".
description: soaring controller through real ArduPlane, JSON albatross, logistic W0 7.8, pitch setpoint, 300 s
plant: jsbsim
wind: logistic
wind_params: {W0: 7.8, delta: 0.6666667, zm: 5.0}
initial: {x: 0.0, y: 0.0, z: 18.0, V: 16.0, gamma: 0.0, psi: 1.5707963267948966}
vehicle: {kind: arduplane, model: json, speedup: 100.0, after_s: 4.0, bring_up_timeout_s: 60.0}
companion:
  preset: soar-real-sensors
  config:
    setpoint: {pitch: {enabled: true, CL: 1.5, schedule: {enabled: true}}}
duration_s: 300.0
link_rate_hz: 50.0
timeouts: {startup_s: 30.0, stall_s: 10.0, stop_s: 5.0}
criteria:
  not_ditched: true
  min_altitude_m: 1.0
expect: fail           # measured: the glider ditches after 46-72 s of the 300 (docs/arduplane.md)
