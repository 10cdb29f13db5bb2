# The second airframe (ds3m, a 3 m, 5 kg RC dynamic-soaring glider) flown by the model-based
# controller from its airframe section alone (preset cycle-ds3m), smooth air, logistic W0 7.8,
# 300 s, both plants, from the shipped start (level at 8 m, 16 m/s, heading West) and from a
# level start 2 m higher: issue 23's second-airframe bar, smooth half. Offline by default;
# `--mode mavlink` flies the same four over MAVLink.
#   python -m sitl campaign cycle-ds3m --out out/campaign/cycle-ds3m
description: the second airframe ds3m, preset cycle-ds3m, both plants, two starts, smooth W0 7.8
base: cycle-ds3m
mode: offline
timeout_s: 900
# Over MAVLink, on a machine at load 10-14, the companion's start-up (CasADi's import) took over
# the default 30 s and its first solve (before t = 0 moves on) over the default 10 s stall limit:
# longer waits for the harness; they change no flight (lockstep; missed frames still count).
set: {timeouts.startup_s: 120.0, timeouts.stall_s: 120.0}
axes:
  - name: plant
    values:
      - {label: JSBSim, set: {plant: jsbsim}}
      - {label: point mass, set: {plant: point-mass}}
  - name: start
    values:
      - {label: shipped, set: {initial.z: 8.0}}
      - {label: level 2 m higher, set: {initial.z: 10.0}}
progress_every: 1
