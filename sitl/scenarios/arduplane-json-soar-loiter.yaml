# The loiter law (preset soar-loiter-real-sensors: a loop always turning left, its height
# locked to the heading, the wind from the wind triangle) flies real ArduPlane SITL in
# GUIDED, and ArduPlane flies the project's JSBSim albatross in the logistic shear of
# `default` (W0 7.8, layer at 5 m) through ArduPilot's JSON backend: the same pair, tow,
# pitch setpoint and CL schedule as `arduplane-json-soar` (docs/arduplane.md), with the
# law changed. The loop banks up to 82 deg, so ArduPlane's roll limit is raised from the
# albatross.parm 60 to 85 deg (the companion's envelope in the preset allows 85).
description: loiter soaring law through real ArduPlane, JSON albatross, logistic W0 7.8, pitch setpoint, 300 s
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
expect: pass           # measured: aloft 300 s and energy-neutral in 4 of 4 flights (docs/arduplane.md)
