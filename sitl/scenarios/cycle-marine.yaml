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
expect: fail           # measured over MAVLink: ditched at 123.6 s (z 0.0..29.2 m, n max 3.6). Plans 2-4,
                       # from the companion's fits, were loops at z 2.5..14 m (k 2.3-2.8); plan 5 (at
                       # 107 s) one at z 17.2..29.7 m with k 0.08, above the layer; the glider lost
                       # its energy, the sea guard levelled the wings at 120 s. The same metrics again with
                       # the companion's link_loss_s lifted to 30 s (a diagnosis run, not shipped).
                       # On a machine loaded enough that a solve outlasts the companion's 1 s
                       # wall-clock link-loss guard, the guard trips and the flight differs (seen:
                       # ditched at 58.6 s). Offline (python -m sitl soar fly cycle-marine) it
                       # sustains the 600 s, 84 cycles.
