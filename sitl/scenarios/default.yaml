# The scenario `make demo` flies: the JSBSim albatross glider in the paper's logistic
# shear, flown by ESC2 with the case-1 set-up, for one minute of simulated time.
description: JSBSim glider, logistic wind, ESC2 (case 1 set-up), 60 s
case: 1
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
