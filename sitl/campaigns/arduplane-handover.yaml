# Issue 24's hand-over bar through real ArduPlane: released 40 m up into ArduPlane's own LOITER,
# the companion takes GUIDED at 12.5 m, soars 300 s (the loiter law, the pitch setpoint with
# its lift feedback), hands back in LOITER. Five flights, the release heading perturbed by
# U(-0.3, 0.3) rad (the pair is not deterministic anyway: ArduPlane runs beside the companion in
# real time, not in lockstep). Two columns: the smooth air with SITL's ideal sensors, and with
# ArduPlane's own sensors as a small autopilot's (vehicle.sensors: realistic).
# Each flight is an ArduPlane, a JSON bridge and a companion on an -I instance of its own
# (sitl.run.arduplane.InstanceClaim); with --workers 2 two run at once on this 2-core machine.
#   python -m sitl campaign arduplane-handover --out out/campaign/arduplane-handover --workers 2
description: hand-over from ArduPlane's LOITER at 40 m, 300 s through ArduPlane, ideal and realistic sensors, 5 flights each
base: arduplane-json-handover-loiter
mode: mavlink
timeout_s: 900
axes:
  - name: sensors
    values:
      - {label: ideal, set: {vehicle.sensors: ideal}}
      - {label: realistic, set: {vehicle.sensors: realistic}}
samples:
  count: 5
  seed: 1
  draw:
    initial.psi: {offset: [-0.3, 0.3]}
progress_every: 1
keep_flights: true     # each flight's folder (tlogs, truth.csv, report.json) under DIR/flights
