# Issue 23's ocean bars for the model-based soaring controller (preset cycle, unchanged), offline
# on the JSBSim albatross: the log layer V_ref 15 with W20 2 m/s turbulence (300 s, the 200 s
# slope window), the paper's logistic W0 7.8 in marine turbulence and in MIL-F-8785C light
# turbulence (600 s, the 400 s slope window: issue 23's criterion for turbulent air). 20
# samples each, on seeds not used to choose anything (101-120): sample s moves the start by
# U(-1, 1) m in height and U(-0.3, 0.3) rad in heading and has its own turbulence seed.
#   python -m sitl campaign cycle-ocean --out out/campaign/cycle-ocean
description: the model-based controller in the ocean's air, 20 held-out seeds each, JSBSim
base: cycle
mode: offline
timeout_s: 3600
axes:
  - name: air
    values:
      - {label: log V_ref 15 W20 2, set: {wind: log, wind_params: {V_ref: 15.0, z_ref: 10.0, z0: 0.03, z_floor: 0.1}, turbulence.intensity: 2.0}}
      - {label: logistic W0 7.8 marine, set: {turbulence.intensity: marine, duration_s: 600.0, criteria.energy_slope_window_s: 400.0}}
      - {label: logistic W0 7.8 MIL light, set: {turbulence.intensity: light, duration_s: 600.0, criteria.energy_slope_window_s: 400.0}}
samples:
  count: 20
  seed: 101
  draw:
    initial.z: {offset: [-1.0, 1.0]}
    initial.psi: {offset: [-0.3, 0.3]}
    turbulence.seed: {seed: true}
figures:
  - {x: air, metric: sustained}
  - {x: air, metric: aloft_s}
progress_every: 10
