"""The tracking law of the model-based soaring controller: the bank that keeps the glider on its planned loop.

The loop's phase is the heading against the mean wind, theta (0 across the wind with it on
the left, pi/2 into it; ``companion.wind_source``), so a gust that slows the turn delays the
reference with it instead of leaving the glider behind a clock. The glider's specific energy
e = z + V^2/2g picks the family member (``companion.cycle_plan.CycleFamily.level_of``): after
a gust took energy it flies a smaller loop; with a surplus it flies the most robust loop
raised by the surplus, whose bottom then crosses less of the shear and harvests less (the
energy's regulator). On that reference,

    phi = phi_ref(theta + psidot_ref lead) - kz (z_ref - z) - kg (gamma_ref - gamma)

clipped to the airframe's bank limit either way (``bank_min_deg`` above -limit keeps the
turn from reversing):
the planned bank a little ahead (the vehicle's roll lag), less bank (more of the lift
upwards) below the reference or climbing too slowly. Pure: one function of the family and
one measured state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from companion.cycle_plan import CycleFamily
from companion.schema import param

G = 9.8


@dataclass(frozen=True, kw_only=True)
class TrackerParams:
    """The config section ``cycle.track``."""

    kz: float = param(0.03, minimum=0.0, doc="bank per m below the reference height, rad/m")
    kg: float = param(1.0, minimum=0.0, doc="bank per rad of path angle below the reference")
    lead_s: float = param(0.2, minimum=0.0, maximum=2.0,
                          doc="the planned bank is taken this far ahead along the loop, s (the roll lag)")
    surplus_share: float = param(0.5, minimum=0.0, maximum=1.0,
                                 doc="above the most robust loop, the share of the surplus energy flown as height "
                                     "(the rest as speed): the loop's bottom rises above the shear, the energy's "
                                     "regulator")
    bank_min_deg: float = param(-89.0, minimum=-89.0, maximum=45.0,
                                doc="the least bank commanded, deg (negative: the turn may reverse; the "
                                    "airframe's limit bounds it either way)")


def track(family: CycleFamily, p: TrackerParams, theta: float, z: float, V: float, gamma: float,
          bank_max: float, g: float = G) -> tuple[float, dict[str, float]]:
    """The bank (rad, the paper's sign: the loop turns left) and the reference it tracked."""
    level = family.level_of(theta, z + V * V / (2.0 * g))
    ref = family.at(theta, level, p.surplus_share)
    ahead = family.at(theta + ref["psidot"] * p.lead_s, level, p.surplus_share) if p.lead_s > 0 else ref
    bank = ahead["phi"] - p.kz * (ref["z"] - z) - p.kg * (ref["gamma"] - gamma)
    ref["level"] = level
    return min(bank_max, max(math.radians(p.bank_min_deg), -bank_max, bank)), ref
