# The model-based soaring controller on the second airframe: the JSBSim ds3m (a 3 m, 5 kg RC
# dynamic-soaring glider, sitl/aircraft.py) in the paper's logistic shear, W0 7.8, from the
# `cycle` scenario's start (level at 8 m, 16 m/s, heading West), its vehicle's CL schedule on.
# The companion preset cycle-ds3m is `cycle` with the ds3m's airframe section and nothing else.
# Measured: docs/results/second-airframe.md.
base: cycle
description: model-based soaring controller, JSBSim ds3m (3 m, 5 kg RC glider), logistic W0 7.8, 300 s
bridge:
  plant: {aircraft: ds3m}
companion: {preset: cycle-ds3m}
expect: pass           # measured offline and over MAVLink (docs/results/second-airframe.md)
