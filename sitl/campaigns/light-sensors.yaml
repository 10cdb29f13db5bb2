# Issue 10's light-turbulence bar with the bridge's realistic sensor set as well (sensors:
# {preset: realistic}: airspeed, baro and attitude noise and offsets, 20 ms attitude and
# 100 ms position latency, WIND lagging 5 s with 0.3 m/s of wander; docs/bridge.md), for
# the loiter law with the WIND message and with the wind triangle. JSBSim, logistic W0 7.8,
# MIL-F-8785C light turbulence (JSBSim's own Dryden model), 300 s, the `default` scenario's
# start and criteria. Each sample s is turbulence seed s, sensor seed s and a start
# perturbed by U(-0.5, 0.5) m in height and U(-0.1, 0.1) rad in heading (the `robustness`
# campaign's samples, so the perfect-sensor rows repeat its light column). Offline.
#   python -m sitl campaign light-sensors --out out/campaign/light-sensors
description: the loiter law in light turbulence with perfect and realistic sensors, WIND message or wind triangle
base: default
mode: offline
timeout_s: 600
set: {turbulence.intensity: light}
axes:
  - name: controller
    values:
      - {label: soar-loiter, set: {companion.preset: soar-loiter}}
      - {label: soar-loiter-real-sensors, set: {companion.preset: soar-loiter-real-sensors}}
  - name: sensors
    values:
      - {label: perfect, set: {sensors.preset: none}}
      - {label: realistic, set: {sensors.preset: realistic}}
samples:
  count: 20
  seed: 1
  draw:
    initial.z: {offset: [-0.5, 0.5]}
    initial.psi: {offset: [-0.1, 0.1]}
    turbulence.seed: {seed: true}
    sensors.seed: {seed: true}
progress_every: 20
