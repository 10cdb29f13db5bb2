# The loiter law `soar-loiter` (same loop, same locator, same 36 s heading reference) for a
# vehicle whose WIND message is an estimator's output, as ArduPlane's EKF3 wind is: it takes
# its wind from each frame's wind triangle instead (ground velocity from
# GLOBAL_POSITION_INT less the airspeed along the heading; companion/wind_triangle.py), as
# `soar-real-sensors` does for the S-cycle law. Nothing here was tuned: the loop's numbers
# are `soar-loiter`'s (offline-tuned, see that preset). Measured offline (README "Real air
# and real sensors": `robustness`, `robustness-wind-lag`, `robustness-sensors`).
preset: soar-loiter
soar:
  wind: {source: triangle}
