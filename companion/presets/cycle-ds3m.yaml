# The model-based soaring controller (preset cycle, nothing else changed) for the second airframe:
# ds3m, a 3 m span, 5 kg radio-controlled dynamic-soaring glider (jsbsim_models/aircraft/ds3m,
# docs/jsbsim.md "The second airframe"). Only the airframe section differs from `cycle`: the glider
# as its owner knows it (mass, wing, polar, the CL its pitch loop holds and its CL schedule, the
# roll rate its loop is limited to). Measured: docs/results/second-airframe.md.
description: the model-based soaring controller for ds3m, a 3 m, 5 kg RC dynamic-soaring glider
preset: cycle
airframe:
  name: ds3m
  mass_kg: 5.0
  wing_area_m2: 0.50
  CD0: 0.018
  K: 0.0208
  CL: 0.95
  schedule_slope: 0.0849
  schedule_above_mps: 20.60
  schedule_CL_min: 0.2703
  roll_rate_max_dps: 143.2   # its roll loop's limit, 2.5 rad/s (full aileron gives 97 deg/s at 13 m/s, more faster)
