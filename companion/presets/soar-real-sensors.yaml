# The soaring controller `soar` (same gains, same locator) for a vehicle whose WIND message
# is an estimator's output, as ArduPlane's EKF3 wind is: seconds of lag and a wandering
# error (the bridge's `sensors: {preset: realistic}` models 5 s and 0.3 m/s). The controller
# takes its wind from each frame's wind triangle instead (ground velocity from
# GLOBAL_POSITION_INT less the airspeed along the heading; companion/wind_triangle.py), so
# the shear locator sees the profile without the lag, and it flies its heading against the
# wind vector averaged over 3 s, so that turbulence near the sea does not swing the
# reference. Measured offline (`python -m sitl campaign robustness-sensors`, 20 seeds; README
# "Real air and real sensors"): with the realistic sensors the `soar` preset sustains 0 of
# 20 (57 s aloft on average), this one 7 of 20 (227 s); against a WIND lagging 0-10 s it
# sustains 20 of 20 (`robustness-wind-lag`); in smooth air with perfect sensors both
# sustain the same winds.
preset: soar
soar:
  wind: {source: triangle, direction_tau_s: 3.0}
