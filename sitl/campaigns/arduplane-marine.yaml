# Issue 24's marine bar through real ArduPlane: the hand-over flight of arduplane-turbulence
# (LOITER at 40 m, GUIDED at 12.5 m, the loiter law, the lift feedback, 600 s, issue 23's
# turbulent-air criterion) in the ocean's turbulence (turbulence.intensity marine: at W0 7.8
# u* 0.27 m/s), five seeds, SITL's ideal sensors and ArduPlane's own sensors as a small
# autopilot's.
#   python -m sitl campaign arduplane-marine --out out/campaign/arduplane-marine --workers 2
description: hand-over through ArduPlane in marine turbulence, 600 s, 5 seeds, ideal and realistic sensors
base: arduplane-json-handover-turbulence-light
mode: mavlink
timeout_s: 1500
set: {turbulence.intensity: marine}
axes:
  - name: sensors
    values:
      - {label: ideal, set: {vehicle.sensors: ideal}}
      - {label: realistic, set: {vehicle.sensors: realistic}}
samples:
  count: 5
  seed: 1
  draw:
    turbulence.seed: {seed: true}
progress_every: 1
