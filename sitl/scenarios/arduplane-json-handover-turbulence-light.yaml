# Real air through ArduPlane (issue 24 item 5): the hand-over flight of arduplane-json-handover-
# loiter (LOITER at 40 m, GUIDED at 12.5 m, the loiter law, the pitch setpoint with its lift
# feedback) in MIL-F-8785C light turbulence (JSBSim's Dryden model; turbulence.seed picks the
# air), 600 s, judged by issue 23's criterion for turbulent air: 600 s flown, no ditch, z >= 1 m,
# n <= 5 and the energy slope over the last 400 s >= -0.005 m/s. The `marine` intensity of
# issue 23 (item 7) is not on this branch yet: set turbulence.intensity to it when it lands
# (sitl/campaigns/arduplane-turbulence.yaml has its column ready, commented).
description: hand-over from ArduPlane's LOITER, loiter law through ArduPlane, MIL light turbulence, 600 s
base: arduplane-json-handover-loiter
duration_s: 600.0
turbulence: {intensity: light, seed: 1}
criteria:
  not_ditched: true
  min_altitude_m: 1.0
  max_load_factor: 5.0
  min_energy_slope_mps: -0.005   # least-squares slope of e over the last 400 s
  energy_slope_window_s: 400.0
  min_time_aloft_s: 600.0
expect: fail           # measured: docs/arduplane.md, "Real air through ArduPlane"
