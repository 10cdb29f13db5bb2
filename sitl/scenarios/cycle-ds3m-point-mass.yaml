# The second airframe on the point mass: ds3m's mass, wing area and polar (read from its JSBSim
# XML, sitl/aircraft.py) and its vehicle's CL 0.95 and CL schedule, the same companion preset
# cycle-ds3m as the JSBSim flight. Measured: docs/results/second-airframe.md.
base: cycle-ds3m
description: model-based soaring controller, point-mass ds3m (3 m, 5 kg RC glider), logistic W0 7.8, 300 s
plant: point-mass
expect: pass           # measured offline and over MAVLink (docs/results/second-airframe.md)
