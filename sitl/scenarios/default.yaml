# The scenario `make demo` flies: the JSBSim albatross glider in the paper's logistic
# shear, flown by ESC2 with the case-1 set-up, for one minute of simulated time.
# Start: case 1's position and heading, but in level flight at 12 m, 14 m/s. The paper's
# case-1 state (a 40 deg dive from 10 m) makes the 6-DOF glider stall at the top of its
# first zoom and ditch at 5.4 s whatever the ESC does (docs/jsbsim.md); from this level
# start the JSBSim glider and the point mass fly the same flight (both ditch at 26.4 s).
# This was the only alternative start tried; nothing else differs from the paper's set-up.
description: JSBSim glider, logistic wind, ESC2 (case 1 set-up), level start, 60 s
case: 1
initial: {z: 12.0, V: 14.0, gamma: 0.0}
plant: jsbsim
companion:
  preset: case1-esc2
duration_s: 60.0
link_rate_hz: 50.0
criteria:
  not_ditched: true
  max_abs_energy_drift: 0.10
  max_load_factor: 5.0
  max_missed_frames: 0         # a timed-out lockstep frame changes the flight
expect: fail           # measured (docs/run.md, 'Shipped scenarios')
