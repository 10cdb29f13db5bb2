# The soaring controller `soar` (same gains, same locator) for a vehicle whose WIND message
# is an estimator's output, as ArduPlane's EKF3 wind is: seconds of lag and a wandering
# error (the bridge's `sensors: {preset: realistic}` models 5 s and 0.3 m/s). The controller
# takes its wind from each frame's wind triangle instead (ground velocity from
# GLOBAL_POSITION_INT less the airspeed along the heading; companion/wind_triangle.py), so
# the shear locator sees the profile without the lag, and it flies its heading against the
# wind vector averaged over 3 s, so that turbulence near the sea does not swing the
# reference. Measured offline (README "Real air and real sensors"): with the realistic
# sensors the `soar` preset stays up 46 s on average (6 seeds, none sustains), this one
# 175 s (1 of 6 sustains); in smooth air with perfect sensors both sustain the same winds.
preset: soar
soar:
  wind: {source: triangle, direction_tau_s: 3.0}
