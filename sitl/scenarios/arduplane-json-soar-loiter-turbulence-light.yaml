# The loiter law through real ArduPlane (`arduplane-json-soar-loiter`: the JSON albatross, the
# pitch setpoint, ArduPlane's roll limit 85 deg) in MIL-F-8785C light turbulence (JSBSim's own
# Dryden model, W20 15 kt, seed 1): issue 10's bar air on the real autopilot.
description: loiter soaring law through real ArduPlane, JSON albatross, logistic W0 7.8, light turbulence (seed 1), 300 s
plant: jsbsim
wind: logistic
wind_params: {W0: 7.8, delta: 0.6666667, zm: 5.0}
initial: {x: 0.0, y: 0.0, z: 18.0, V: 16.0, gamma: 0.0, psi: 1.5707963267948966}
vehicle:
  kind: arduplane
  model: json
  speedup: 100.0
  after_s: 4.0
  bring_up_timeout_s: 60.0
  params: {ROLL_LIMIT_DEG: 85}
companion:
  preset: soar-loiter-real-sensors
  config:
    setpoint: {pitch: {enabled: true, CL: 1.5, schedule: {enabled: true}}}
duration_s: 300.0
link_rate_hz: 50.0
timeouts: {startup_s: 30.0, stall_s: 10.0, stop_s: 5.0}
criteria:
  not_ditched: true
  min_altitude_m: 1.0
expect: fail           # measured: up 300 s, but below 1 m once and -0.021 m/s (before the bottom
                       # profile it ditched after 130.5 s; docs/arduplane.md)
turbulence: {intensity: light, seed: 1}
