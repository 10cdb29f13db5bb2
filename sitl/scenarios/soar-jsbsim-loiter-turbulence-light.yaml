# Issue 10's bar flight: the loiter law (companion preset soar-loiter) in MIL-F-8785C light
# turbulence (JSBSim's own Dryden model, W20 15 kt, seed 1), otherwise the default scenario.
# The expectation is what was measured over MAVLink (README "Real air and real sensors").
description: soaring controller with the loiter law, JSBSim, logistic W0 7.8, light turbulence (seed 1)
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
expect: pass           # measured: z 2.2..19.8 m, energy slope +0.006 m/s (seed 1 only: 11 of 20
                       # seeds sustain over MAVLink; before the bottom profile this one ditched; README)
turbulence: {intensity: light, seed: 1}
