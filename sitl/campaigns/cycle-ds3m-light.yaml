# The second airframe in MIL-F-8785C light turbulence (W20 7.7 m/s; JSBSim's own Dryden model,
# the point mass's sitl/turbulence.py, seeded), logistic W0 7.8, preset cycle-ds3m, both plants,
# 10 seeds (an indication, not the bar's 20), each a turbulence seed and a start perturbed by
# U(-1, 1) m in height and U(-0.3, 0.3) rad in heading around the shipped start, judged by issue
# 23's turbulent criterion: 600 s flown, no ditch, z >= 1 m, n <= 5, energy slope over the last
# 400 s >= -0.005 m/s. Offline.
#   python -m sitl campaign cycle-ds3m-light --out out/campaign/cycle-ds3m-light
description: the second airframe ds3m in MIL light turbulence, both plants, 10 seeds, 600 s
base: cycle-ds3m
mode: offline
timeout_s: 1800
set: {turbulence.intensity: light, duration_s: 600.0, criteria.energy_slope_window_s: 400.0}
axes:
  - name: plant
    values:
      - {label: JSBSim, set: {plant: jsbsim}}
      - {label: point mass, set: {plant: point-mass}}
samples:
  count: 10
  seed: 1
  draw:
    initial.z: {offset: [-1.0, 1.0]}
    initial.psi: {offset: [-0.3, 0.3]}
    turbulence.seed: {seed: true}
progress_every: 2
