# Issue 24's watchdog bar: the companion killed (SIGKILL) at five times spread over a loop of the
# loiter law (9-10 s), 100-108 s into the flight, and restarted 3 s (wall) later, with the Lua
# watchdog on the autopilot and without it (ArduPlane's fixed 3 s GUIDED timeout alone). The
# pair runs at real time (speedup 1), so a flight is 160 s of wall time.
#   python -m sitl campaign arduplane-watchdog --out out/campaign/arduplane-watchdog --workers 2
description: companion kill -9 and restart through ArduPlane, Lua watchdog on and off, 5 kill times over a loop
base: arduplane-json-watchdog-restart
mode: mavlink
timeout_s: 900
axes:
  - name: watchdog
    values:
      - {label: "on", set: {vehicle.watchdog.enabled: true}}
      - {label: "off", set: {vehicle.watchdog.enabled: false}}
  - name: kill_at_s
    values:
      - {label: "100", set: {companion_restart.kill_at_s: 100.0}}
      - {label: "102", set: {companion_restart.kill_at_s: 102.0}}
      - {label: "104", set: {companion_restart.kill_at_s: 104.0}}
      - {label: "106", set: {companion_restart.kill_at_s: 106.0}}
      - {label: "108", set: {companion_restart.kill_at_s: 108.0}}
progress_every: 1
keep_flights: true     # each flight's folder (tlogs, truth.csv, report.json) under DIR/flights
