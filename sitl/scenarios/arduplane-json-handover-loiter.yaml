# The hand-over as in the field (issue 24): ArduPlane flies first, the companion takes over, and
# hands back. The JSON albatross is towed 40 m up (heading North, into the wind) and released into
# ArduPlane's own LOITER (a glider: THR_MAX 0, so TECS holds the airspeed and the loiter glides
# down at about 1 m/s); the companion starts while ArduPlane loiters, and takes GUIDED once the
# vehicle is at or below `link.guided_below_m` (the height from which the loiter law soars on
# ArduPlane: it dives into the sea from 40-60 m, issue 23 item 5); its 300 s count from then.
# When it stops (duration, SIGTERM) it hands the vehicle back in LOITER (`link.mode_at_exit`);
# report.json's link.modes lists ArduPlane's mode changes from gcs.tlog's HEARTBEATs.
# The pitch setpoint holds the CL schedule with the lift feedback on (setpoint.pitch.feedback:
# the CL the accelerometer measures); at 70-80 deg of bank that needs pitch setpoints past
# albatross.parm's +-25 deg, so ArduPlane's pitch limits are raised to +-40 deg with its roll
# limit (the companion clips at its own max_deg/min_deg, 40, first).
description: hand-over from ArduPlane's LOITER at 40 m, loiter law through real ArduPlane, back to LOITER, 300 s
base: arduplane-json-soar-loiter
initial: {x: 0.0, y: 0.0, z: 40.0, V: 16.0, gamma: 0.0, psi: 1.5707963267948966}
vehicle:
  release_mode: LOITER
  speedup: 5.0        # a ceiling while the companion starts (ArduPlane loiters meanwhile; uncapped 20-26x)
  after_s: 6.0
  params: {ROLL_LIMIT_DEG: 85, PTCH_LIM_MAX_DEG: 40, PTCH_LIM_MIN_DEG: -40}
companion:
  preset: soar-loiter-real-sensors
  config:
    setpoint: {pitch: {enabled: true, CL: 1.5, schedule: {enabled: true}, feedback: {enabled: true}}}
    link: {guided_below_m: 12.5, mode_at_exit: LOITER}
criteria:
  not_ditched: true
  min_altitude_m: 1.0
  max_load_factor: 5.0
  min_energy_slope_mps: -0.005   # least-squares slope of e over the last 200 s
  energy_slope_window_s: 200.0
expect: pass
