# Issue 24's real-air bars through real ArduPlane: the hand-over flight in MIL-F-8785C light
# turbulence, 600 s, five seeds, with SITL's ideal sensors and with ArduPlane's own sensors as a
# small autopilot's (vehicle.sensors: realistic); issue 23's turbulent-air criterion (the
# scenario's). The same flights in the ocean's turbulence: the campaign arduplane-marine.
#   python -m sitl campaign arduplane-turbulence --out out/campaign/arduplane-turbulence --workers 2
description: hand-over through ArduPlane in MIL light turbulence, 600 s, 5 seeds, ideal and realistic sensors
base: arduplane-json-handover-turbulence-light
mode: mavlink
timeout_s: 1500
axes:
  - name: air
    values:
      - {label: light, set: {turbulence.intensity: light}}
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
keep_flights: true     # each flight's folder (tlogs, truth.csv, report.json) under DIR/flights
