# Issue 23's MIL light bar over MAVLink (>= 10 of 20): the model-based controller (preset cycle,
# unchanged) on the JSBSim albatross in MIL-F-8785C light turbulence, W0 7.8, 600 s, issue 23's
# turbulent criterion, on cycle-ocean's held-out draws (seeds 101-120: the same starts and
# turbulence seeds as its MIL light column, so each flight pairs with its offline twin), headless
# lockstep runs of bridge and companion.
#   python -m sitl campaign cycle-light-mavlink --out out/campaign/cycle-light-mavlink --workers 2
description: the model-based controller in MIL light turbulence over MAVLink, 20 held-out seeds, 600 s
base: cycle
mode: mavlink
timeout_s: 1800
set: {turbulence.intensity: light, duration_s: 600.0, criteria.energy_slope_window_s: 400.0}
samples:
  count: 20
  seed: 101
  draw:
    initial.z: {offset: [-1.0, 1.0]}
    initial.psi: {offset: [-0.3, 0.3]}
    turbulence.seed: {seed: true}
progress_every: 5
