# Issue 23's hand-over bar: the model-based soaring controller (preset cycle, unchanged) handed
# the JSBSim albatross in level flight anywhere on a grid of heights 6/12/25/40/60 m, airspeeds
# 13/18 m/s and four headings (East, North = into the wind, West, South), smooth logistic W0
# 7.8, 300 s each (40 starts). Offline.
#   python -m sitl campaign cycle-starts --out out/campaign/cycle-starts
description: the model-based controller handed over level at 40 starts (z 6-60 m, V 13/18, 4 headings)
base: cycle
mode: offline
timeout_s: 1800
axes:
  - name: z
    values:
      - {label: "6", set: {initial.z: 6.0}}
      - {label: "12", set: {initial.z: 12.0}}
      - {label: "25", set: {initial.z: 25.0}}
      - {label: "40", set: {initial.z: 40.0}}
      - {label: "60", set: {initial.z: 60.0}}
  - name: V
    values:
      - {label: "13", set: {initial.V: 13.0}}
      - {label: "18", set: {initial.V: 18.0}}
  - name: heading
    values:
      - {label: East, set: {initial.psi: 0.0}}
      - {label: North, set: {initial.psi: 1.5707963}}
      - {label: West, set: {initial.psi: 3.1415927}}
      - {label: South, set: {initial.psi: 4.7123890}}
figures:
  - {x: z, y: heading, metric: sustained}
progress_every: 10
