# The default soaring flight (JSBSim, logistic W0 7.8, 300 s) with the companion killed
# (SIGKILL) at t = 100 s and a new one started 0.5 s (wall) later, on a vehicle whose
# GUIDED attitude timeout is 0.5 s instead of ArduPlane's hard-coded 3 s. With the 3 s
# timeout (`faults-default-restart`) the glider flies the dead companion's last bank into
# the sea; with 0.5 s it is wings level within half a second of the last setpoint and the
# new companion takes it over through the hand-over (60 deg/s for at least 1 s: at_start
# on here). In lockstep (timeout 0.02 s) the vehicle flies on while the new process starts,
# so the outage in flight time is the process's start time: about 1.2 s on an unloaded
# machine; docs/run.md, "Faults", gives what it measured, over several kill times.
description: default soaring flight, companion killed at 100 s and restarted, GUIDED timeout 0.5 s
plant: jsbsim
wind: logistic
wind_params: {W0: 7.8, delta: 0.6666667, zm: 5.0}
initial: {x: 0.0, y: 0.0, z: 8.0, V: 16.0, gamma: 0.0, psi: 3.14159265}
bridge:
  plant: {CL_schedule: {enabled: true}}
  params: {GUIDED_TIMEOUT: 0.5}
companion:
  preset: soar
  config: {envelope: {handover: {at_start: true}}}
duration_s: 300.0
link_rate_hz: 50.0
lockstep_timeout_s: 0.02
companion_restart: {kill_at_s: 100.0, restart_after_s: 0.5}
criteria:
  not_ditched: true
  min_altitude_m: 1.0
  min_energy_slope_mps: -0.005
  energy_slope_window_s: 200.0
  min_time_aloft_s: 300.0
expect: pass           # measured (docs/run.md, "Faults")
