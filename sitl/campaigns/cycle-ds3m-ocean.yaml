# The second airframe in the ocean's turbulence and in MIL-F-8785C light turbulence (issue 23's
# second-airframe bar: "sustains W0 7.8 smooth and in marine turbulence from its airframe section
# alone"): preset cycle-ds3m, logistic W0 7.8, both plants, 600 s judged by issue 23's turbulent
# criterion (no ditch, z >= 1 m, n <= 5, energy slope over the last 400 s >= -0.005 m/s). 10
# samples each (an indication; the bar's campaigns have 20), on cycle-ocean's held-out seeds
# (101-110, the same draws as its first ten): sample s moves the start by U(-1, 1) m in height and
# U(-0.3, 0.3) rad in heading and has its own turbulence seed. Offline.
#   python -m sitl campaign cycle-ds3m-ocean --out out/campaign/cycle-ds3m-ocean
description: the second airframe ds3m in marine and MIL light turbulence, both plants, 10 held-out seeds, 600 s
base: cycle-ds3m
mode: offline
timeout_s: 3600
set: {duration_s: 600.0, criteria.energy_slope_window_s: 400.0}
axes:
  - name: air
    values:
      - {label: marine, set: {turbulence.intensity: marine}}
      - {label: MIL light, set: {turbulence.intensity: light}}
  - name: plant
    values:
      - {label: JSBSim, set: {plant: jsbsim}}
      - {label: point mass, set: {plant: point-mass}}
samples:
  count: 10
  seed: 101
  draw:
    initial.z: {offset: [-1.0, 1.0]}
    initial.psi: {offset: [-0.3, 0.3]}
    turbulence.seed: {seed: true}
progress_every: 5
