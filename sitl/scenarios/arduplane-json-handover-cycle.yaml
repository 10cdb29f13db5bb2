# The product's soaring controller through real ArduPlane, as in the field (issue 24 item 6): the
# hand-over of `arduplane-json-handover-loiter` (towed to 40 m, released into ArduPlane's own
# LOITER, GUIDED taken at 12.5 m, LOITER again at the stop), flown by the preset `cycle` as on our
# bridge plus the vehicle's own settings: the pitch setpoint holding the CL schedule with the lift
# feedback, the hand-over heights, and a planner that never waits (ArduPlane is not in lockstep
# with the companion: a solve flies on the previous plan and is counted late if it is).
description: hand-over from ArduPlane's LOITER at 40 m, the cycle controller through real ArduPlane, back to LOITER, 300 s
base: arduplane-json-handover-loiter
vehicle:
  speedup: 2.0
companion:
  preset: cycle
  config:
    setpoint: {pitch: {enabled: true, CL: 1.5, schedule: {enabled: true}, feedback: {enabled: true}}}
    link: {guided_below_m: 12.5, mode_at_exit: LOITER}
    cycle: {planner: {wait: false}}
expect: fail           # measured: GUIDED taken at 12.5 m (t 50.6 s), ditched at 36.9 s of the companion's
                       # flight, 9 s after: on the first loop, planned in the prior before any fit, a
                       # climb to 18 m then a dive the sea guard caught at 7.2 m (-43 deg) and again at
                       # 6.4 m, and the sea. The same entry fails from low hand-overs on our bridge
                       # (docs/results/cycle.md, "Hand-over from anywhere").
