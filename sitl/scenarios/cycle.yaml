# The model-based soaring controller (companion preset cycle) on the default flight: the JSBSim
# albatross in the paper's logistic shear, W0 7.8, level at 8 m, 16 m/s, heading West. It is
# told nothing of the wind: it plans its first loop in a prior (a log layer through the wind it
# measures at hand-over) and re-plans once its own fit of the profile is trusted. Its planner
# runs in a child process; in lockstep a re-plan holds the loop at its due time for what is left
# of the solve's wall time (0.3-1 s; on a loaded machine a monotone fit's solve was seen past
# 10 s, which the runner took for a hung companion), hence the lockstep and stall timeouts of
# a minute. The flight, in lockstep, is the same whatever the wait.
base: default
description: model-based soaring controller, JSBSim, logistic W0 7.8, 300 s
companion: {preset: cycle}
lockstep_timeout_s: 60.0
timeouts: {stall_s: 60.0}
expect: pass
