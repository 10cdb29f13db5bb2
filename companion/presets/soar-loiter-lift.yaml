# The loiter law `soar-loiter` with its dive's pull-out planned on the lift the wing has
# (companion/loiter_law.py): in the bottom profile's window the braking deceleration is half
# the lift above 1 g the held CL gives at the present airspeed (0.1-1 g, against the fixed
# 0.5 g), and half the bank is the one that asks that lift for the profile's vertical
# acceleration directly. A glider that comes over the top slow starts braking higher; a
# gust that changes the airspeed changes the bank at once.
#
# It needs the vehicle's lift: the JSBSim albatross (8.5 kg, 0.65 m^2, CL 1.5, sea level)
# carries its weight at 11.81 m/s, and the soaring scenarios' CL schedule (the bridge's
# plant.CL_schedule, sitl/bridge/default.yaml) unloads it above 18.75 m/s by 0.1473 of CL
# per m/s, to at least 0.4268 (the schedule's defaults, as for setpoint.pitch.schedule).
# Another airframe needs its own.
#
# PICKED BY HAND OFFLINE, and labelled so: the mix 0.5 and the gain 2 /s among ten variants,
# the share 0.5 among two, on 40 light-turbulence flights of the offline `default` flight
# (turbulence seeds 1-40), the loop's other numbers unchanged; each alone and the two
# together were then flown on 200 other seeds (101-300), where the pair was picked, and the
# pair on 200 more (301-500). Measured where nothing was picked, it is NO BETTER than `soar-loiter`:
# `python -m sitl campaign loiter-lift-pullout` 77 of 200 sustain with each, and over
# MAVLink (`light-mavlink`) 11 of 20 with each (README "Real air and real sensors").
preset: soar-loiter
soar:
  loiter:
    bottom_lift_share: 0.5
    bottom_inversion_mix: 0.5
    bottom_vz_gain: 2.0
    lift: {one_g_airspeed: 11.8145, CL: 1.5, schedule: {enabled: true}}  # the schedule's defaults are the bridge's
