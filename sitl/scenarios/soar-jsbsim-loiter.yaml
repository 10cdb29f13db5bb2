# The default flight (JSBSim, logistic W0 7.8, the same start and criteria) flown by the
# soaring controller with the loiter law (companion preset soar-loiter, companion/loiter_law.py).
description: soaring controller with the loiter law, JSBSim, logistic W0 7.8, 300 s
plant: jsbsim
wind: logistic
wind_params: {W0: 7.8, delta: 0.6666667, zm: 5.0}
initial: {x: 0.0, y: 0.0, z: 8.0, V: 16.0, gamma: 0.0, psi: 3.14159265}
bridge:
  plant: {CL_schedule: {enabled: true}}
companion:
  preset: soar-loiter
duration_s: 300.0
link_rate_hz: 50.0
criteria:
  not_ditched: true
  min_altitude_m: 1.0
  max_load_factor: 5.0
  min_energy_slope_mps: -0.005   # least-squares slope of e over the last 200 s
  energy_slope_window_s: 200.0
  max_missed_frames: 0
expect: pass           # measured (README, "Real air and real sensors")
