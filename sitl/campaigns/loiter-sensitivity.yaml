# How sensitive the loiter law's share in light turbulence is to its own numbers: the
# `soar-loiter` preset, each of five of its loop's numbers and the three of its bottom profile
# moved by -20 % and +20 % alone (values written out: 0.8 and 1.2 times the preset's), and
# the preset's two structural choices undone: the heading reference's wind not averaged
# (0 s, as `soar`) or over 10 s instead of 36.5 s, and 3 samples per locator bin instead of
# 50. JSBSim, logistic W0 7.8, MIL-F-8785C light turbulence, 300 s, the `robustness`
# campaign's 20 samples. Offline.
#   python -m sitl campaign loiter-sensitivity --out out/campaign/loiter-sensitivity
description: the loiter law in light turbulence with its numbers moved one at a time, 20 seeds
base: default
mode: offline
timeout_s: 600
set: {companion.preset: soar-loiter, turbulence.intensity: light}
axes:
  - name: change
    values:
      - {label: preset, set: {companion.config.soar.loiter.amplitude_m: 4.657}}
      - {label: amplitude_m -20%, set: {companion.config.soar.loiter.amplitude_m: 3.726}}
      - {label: amplitude_m +20%, set: {companion.config.soar.loiter.amplitude_m: 5.588}}
      - {label: bottom_heading -20%, set: {companion.config.soar.loiter.bottom_heading: -0.290}}
      - {label: bottom_heading +20%, set: {companion.config.soar.loiter.bottom_heading: -0.436}}
      - {label: climb_angle -20%, set: {companion.config.soar.loiter.climb_angle: 0.272}}
      - {label: climb_angle +20%, set: {companion.config.soar.loiter.climb_angle: 0.408}}
      - {label: kz -20%, set: {companion.config.soar.loiter.kz: 0.0339}}
      - {label: kz +20%, set: {companion.config.soar.loiter.kz: 0.0509}}
      - {label: max_path_angle -20%, set: {companion.config.soar.loiter.max_path_angle: 0.513}}
      - {label: max_path_angle +20%, set: {companion.config.soar.loiter.max_path_angle: 0.769}}
      - {label: bottom_pullout_g -20%, set: {companion.config.soar.loiter.bottom_pullout_g: 0.4}}
      - {label: bottom_pullout_g +20%, set: {companion.config.soar.loiter.bottom_pullout_g: 0.6}}
      - {label: bottom_window -20%, set: {companion.config.soar.loiter.bottom_window: 1.28}}
      - {label: bottom_window +20%, set: {companion.config.soar.loiter.bottom_window: 1.92}}
      - {label: bottom_max_m -20%, set: {companion.config.soar.loiter.bottom_max_m: 2.64}}
      - {label: bottom_max_m +20%, set: {companion.config.soar.loiter.bottom_max_m: 3.96}}
      - {label: heading wind averaged 0 s, set: {companion.config.soar.wind.direction_tau_s: 0.0}}
      - {label: heading wind averaged 10 s, set: {companion.config.soar.wind.direction_tau_s: 10.0}}
      - {label: locator bins of 3 samples, set: {companion.config.soar.shear.min_samples: 3}}
samples:
  count: 20
  seed: 1
  draw:
    initial.z: {offset: [-0.5, 0.5]}
    initial.psi: {offset: [-0.1, 0.1]}
    turbulence.seed: {seed: true}
progress_every: 20
