"""A model-based guard against the sea: predict the best recovery, and fly it when it is about to be too late.

A loop's bottom sits a few metres above the sea, where the shear is. A gust, or a tracking
error in a fast dive, can put the glider where no bank the tracker asks for will pull it out:
with the lift held by the vehicle's CL schedule (which unloads the wing at speed) the pull-out
needs height. The guard asks the airframe's point-mass model (``companion.flight_model``, in
the planned profile) every frame while the glider descends: if it rolled wings level now, at
the airframe's roll rate after ``delay_s``, how low would it go? When that lowest height is
below ``floor_m`` it commands wings level until the predicted bottom is back above
``release_m`` and the glider climbs. It is a ground-collision avoidance system's logic (the
recovery flown at the last moment it still works), not a law: in flights that stay clear of
the sea it never acts. Pure: numbers in, a decision out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from companion.airframe import Airframe
from companion.flight_model import SCALAR_OPS, derivatives
from companion.schema import param


@dataclass(frozen=True, kw_only=True)
class GuardParams:
    """The config section ``cycle.guard``."""

    enabled: bool = param(True, doc="fly the wings-level recovery when it is about to be too late")
    floor_m: float = param(1.2, minimum=0.0, doc="the recovery's lowest predicted height that engages it, m")
    release_m: float = param(2.0, minimum=0.0, doc="released when the predicted bottom is above this and climbing, m")
    delay_s: float = param(0.15, minimum=0.0, maximum=2.0, doc="the vehicle's lag before its roll starts, s")
    horizon_s: float = param(3.0, minimum=0.2, maximum=10.0, doc="how far ahead the recovery is predicted, s")
    step_s: float = param(0.05, minimum=0.005, maximum=0.5, doc="the prediction's integration step, s")


def recovery_bottom(airframe: Airframe, profile: Any, p: GuardParams, z: float, V: float, gamma: float,
                    psi_w: float, phi: float) -> float:
    """The lowest height (m) of a wings-level recovery started now, by the point-mass model."""
    glider = airframe.glider_params()
    rate = airframe.roll_rate_max
    state = [0.0, 0.0, z, V, gamma, psi_w]
    lowest, t, h = z, 0.0, p.step_s

    def f(s: list[float], bank: float) -> tuple[float, ...]:
        return derivatives(s, bank, profile, glider, CL=airframe.CL_target(float(s[3])), xp=SCALAR_OPS)

    while t < p.horizon_s:
        bank = phi if t < p.delay_s else math.copysign(max(0.0, abs(phi) - rate * (t - p.delay_s)), phi)
        k1 = f(state, bank)
        k2 = f([a + 0.5 * h * b for a, b in zip(state, k1)], bank)
        k3 = f([a + 0.5 * h * b for a, b in zip(state, k2)], bank)
        k4 = f([a + h * b for a, b in zip(state, k3)], bank)
        state = [a + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(state, k1, k2, k3, k4)]
        t += h
        lowest = min(lowest, state[2])
        if state[4] > 0.0 and bank == 0.0 or state[3] < 1.0:  # climbing wings level: the bottom is behind
            break
    return lowest


class SeaGuard:
    def __init__(self, params: GuardParams, airframe: Airframe) -> None:
        self.params, self.airframe = params, airframe
        self.active = False
        self.engagements = 0
        self.last_bottom = math.nan

    def check(self, profile: Any, z: float, V: float, gamma: float, psi_w: float, phi: float) -> bool:
        """Whether to fly the recovery (wings level) now; engages and releases with hysteresis."""
        p = self.params
        if not p.enabled or profile is None or (gamma >= 0.0 and not self.active):
            return self.active and p.enabled
        self.last_bottom = recovery_bottom(self.airframe, profile, p, z, V, gamma, psi_w, phi)
        if not self.active and self.last_bottom < p.floor_m:
            self.active = True
            self.engagements += 1
        elif self.active and self.last_bottom >= p.release_m and gamma > 0.0:
            self.active = False
        return self.active
