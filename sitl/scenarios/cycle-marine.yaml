# The model-based soaring controller (companion preset cycle) in the ocean's turbulence: the
# cycle scenario (the JSBSim albatross in the paper's logistic shear, W0 7.8, level at 8 m,
# 16 m/s, heading West) with turbulence intensity marine (sitl/marine_turbulence.py,
# docs/bridge.md): the friction velocity from the 10 m wind (7.80 m/s) and Large and Pond's
# sea-surface drag coefficient (1.2e-3), u* = 0.270 m/s, so sigma_u / sigma_v / sigma_w =
# 2.4 / 1.9 / 1.25 u* = 0.65 / 0.51 / 0.34 m/s; JSBSim flies its own Dryden model at
# W20 = 12.5 u* = 3.38 m/s (its sigma_w is that, its sigma_u = sigma_v 0.66 m/s at 3 m).
# Judged as turbulent air is (issue 23): 600 s flown, the energy slope over the last 400 s.
# A re-plan holds the lockstep loop for the solve's wall time, which on a loaded machine was
# seen at 10 s: the bridge and the runner wait up to a minute (the flight, in lockstep, is
# the same whatever the wait).
base: cycle
description: model-based soaring controller, JSBSim, logistic W0 7.8, marine turbulence (u* 0.27 m/s, seed 1), 600 s
turbulence: {intensity: marine, seed: 1}
duration_s: 600.0
criteria: {energy_slope_window_s: 400.0}
lockstep_timeout_s: 60.0
timeouts: {stall_s: 60.0}
expect: fail           # measured over MAVLink: ditched at 34.8 s. Its first fit (monotone, base -0.61
                       # m/s over 2.5..27 m, gusts in it) gave a loop of k 0.07 at 16..32 m, above the
                       # layer; the prior's k was 0.69, and the refusal of a poorer plan applies between
                       # fits only. Offline (python -m sitl soar fly cycle-marine) the fit's loop is
                       # fine (k 2.30) and the sea guard's wings-level recoveries at 17 and 21 s (in
                       # the gusts) end it at 27 s; with cycle.guard.enabled false it stays up (120 s
                       # checked). The held-out campaign cycle-ocean sustains 20 of 20 marine seeds
                       # (101-120); this is seed 1 (docs/results/cycle.md).
