# A companion killed (SIGKILL) at t = 100 s of its flight through real ArduPlane and restarted
# 3 s (wall) later, with the Lua watchdog on the autopilot (sitl/arduplane/scripts/
# companion_watchdog.lua): when the setpoints stop for 0.3 s in GUIDED, ArduPlane goes to FBWA
# (wings level) instead of flying the last setpoint for its fixed 3 s GUIDED timeout, and back
# to GUIDED when the setpoints come again. The pair runs at most at real time (speedup 1), so
# the outage is the 3 s plus the new companion's start (Python, streams, GUIDED: about 0.5 s):
# longer than ArduPlane's 3 s timeout, as a companion computer's service restarting after a
# crash can take. The loiter law and the pitch setpoint as in arduplane-json-soar-loiter; 160 s
# in all: 55 s of soaring after the restart.
# Kill times over a cycle (the loop takes 9-10 s): companion_restart.kill_at_s 100, 102, ...
description: loiter law through ArduPlane, companion kill -9 at 100 s and restart, Lua watchdog, 160 s
base: arduplane-json-soar-loiter
vehicle:
  speedup: 1.0
  watchdog: {enabled: true, timeout_s: 0.3, mode: FBWA, resume: 5}
duration_s: 160.0
companion_restart: {kill_at_s: 100.0, restart_after_s: 3.0}
expect: pass
