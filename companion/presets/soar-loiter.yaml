# The soaring controller with the loiter law (companion/loiter_law.py) instead of the
# S-cycle law: a loop flown always turning left, the steepness of its bank alone moving
# the glider up and down so that its height follows the heading (lowest across the wind,
# climbing through the shear layer into the wind, highest across it the other way, diving
# through the layer downwind). It never reverses its turn, so a gust cannot put the turn
# out of step with the height, which is how the S-cycle law fails in turbulence.
#
# OFFLINE-TUNED, and labelled so: the loop's eleven numbers, the locator's offset and the
# heading reference's averaging come from a random search and then a local search on the
# JSBSim albatross in the `default` flight (logistic W0 7.8, the perturbed starts of the
# robustness campaign) in MIL-F-8785C light turbulence, scored on 4 turbulence seeds plus
# one smooth-air flight that had to sustain; this set was picked among the search's best
# six by 16 further seeds (README "Real air and real sensors" has the numbers, and the
# ones it does not reach). zc_min was raised by hand (6 -> 7.5 m) after a thin layer at 3 m
# put the loop's bottom in the sea.
preset: soar
soar:
  form: loiter
  law: {zc: 8.4}             # the loop's mid height until the locator has found the layer
  loiter:
    amplitude_m: 4.657       # the reference loop: mid height -+ 4.7 m
    bottom_heading: -0.363   # rad against the wind: lowest 21 deg past across-the-wind, wind on the left
    climb_angle: 0.340       # rad (19 deg), the reference path angle's amplitude
    kz: 0.0424               # rad of path angle per m below the reference height
    max_path_angle: 0.641    # rad (37 deg)
    bank_mid: 0.893          # rad (51 deg)
    k_gamma: 1.523           # rad of bank per rad of path angle above the reference
    k_gamma_rate: 0.615      # s
    bank_min: 0.052          # rad (3 deg)
    bank_max: 1.436          # rad (82 deg)
    top_airspeed: 9.216      # m/s: a loop the energy cannot top at this speed is flattened
    turn: 1
    # The dive's last 1.6 rad (92 deg) of loop phase fly a path angle that brakes onto the
    # loop's bottom at 0.5 g, the bottom never above 3.3 m (companion/loiter_law.py). Added by
    # hand with the rest of the loop unchanged; the three numbers were picked on 40
    # light-turbulence flights of the offline `default` flight, turbulence seeds 1-40
    # (0.3-0.7 g, 0.8-3.0 rad, a bottom at 3.3 m, at zc - A0, or the lower of the two).
    # Measured on 200 other seeds: `python -m sitl campaign loiter-bottom-profile` (README).
    bottom_pullout_g: 0.5
    bottom_window: 1.6
    bottom_max_m: 3.3
  # The heading reference: the WIND vector averaged over 36 s. Near the sea the mean wind is
  # weak and turbulence swings each frame's direction; with the 0 s of `soar` the loop's
  # phase swings with it (light turbulence, 20 seeds, `python -m sitl campaign
  # loiter-sensitivity`, with the bottom profile: 2/20 sustained and 129 s aloft with 0 s,
  # 7/20 and 263 s with 10 s, 10/20 and 274 s with this; before it 0/20, 4/20 and 8/20).
  wind: {direction_tau_s: 36.5}
  shear:
    offset_m: 2.926          # mid height = located layer + this
    zc_min: 7.5
    zc_max: 14.0
    # A bin needs 50 samples before it counts: in turbulence a bin visited a few times at the
    # loop's top shows a steeper gradient than the layer (with 3: 8/20 sustained, 263 s
    # aloft, with the bottom profile; 1/20 and 117 s before it; same campaign)
    min_samples: 50
envelope:
  bank_limit_deg: 85.0       # the loop banks up to 82 deg; the product default 60 would cap it
