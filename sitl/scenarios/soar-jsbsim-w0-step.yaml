# A changing wind (issue 10): the mean wind steps from W0 7.8 to 5.0 m/s at t = 150 s.
# The soaring controller (preset soar) on JSBSim, the default scenario's start and criteria;
# the wind changes through the whole chain (the plant's wind vector, the bridge's WIND message).
description: soaring controller, JSBSim, logistic W0 7.8 stepping to 5.0 at 150 s
plant: jsbsim
wind: logistic
wind_params: {W0: 7.8, delta: 0.6666667, zm: 5.0}
initial: {x: 0.0, y: 0.0, z: 8.0, V: 16.0, gamma: 0.0, psi: 3.14159265}
bridge:
  plant: {CL_schedule: {enabled: true}}
companion:
  preset: soar
duration_s: 300.0
link_rate_hz: 50.0
criteria:
  not_ditched: true
  min_altitude_m: 1.0
  max_load_factor: 5.0
  min_energy_slope_mps: -0.005   # least-squares slope of e over the last 200 s
  energy_slope_window_s: 200.0
  max_missed_frames: 0
expect: pass           # measured (README, 'Soaring')
wind_schedule: {from_deg: 0.0, events: [{at_s: 150.0, W0: 5.0}]}
