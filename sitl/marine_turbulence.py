"""The ocean's turbulence (turbulence intensity ``marine``): Dryden spectra whose intensities
follow the mean wind over the sea through the friction velocity u* of the neutral surface layer.

Pure functions only (``sitl.air`` builds the flight's ``TurbulenceSpec`` from them):

* **u*** from the mean wind. A logarithmic profile W(z) = (u*/kappa) ln(z/z0) carries its own
  u* = kappa V_ref / ln(z_ref/z0) (kappa = 0.4). A profile without a roughness (the paper's
  logistic layer) gets it from its 10 m wind U10 and the neutral open-ocean drag coefficient
  of Large and Pond (1981, J. Phys. Oceanogr. 11, 324-336): 10^3 C_D = 1.2 for 4 <= U10 < 11 m/s,
  0.49 + 0.065 U10 for 11 <= U10 <= 25 m/s (held at its end values outside that range, which
  their measurements do not cover), u* = sqrt(C_D) U10. Charnock's relation z0 = alpha u*^2/g
  (``charnock_friction_velocity``, alpha 0.011 for the open ocean) gives the same u* within 5 %
  for U10 7-15 m/s (at the paper's W0 7.8: -1.7 %, or +3.6 % with the fetch-limited 0.018) and
  10-16 % less at 3-5 m/s; Large and Pond is taken because it is a direct open-ocean
  measurement of the neutral 10 m drag, explicit in U10, with no alpha to choose.
* **Intensities** of the neutral surface layer, the same at every height in it (Monin-Obukhov
  similarity): sigma_u = 2.4 u*, sigma_v = 1.9 u*, sigma_w = 1.25 u* (Panofsky and Dutton 1984,
  *Atmospheric Turbulence*, ch. 7; sigma_w = 1.25 u* is also the neutral limit of Kaimal and
  Finnigan 1994, *Atmospheric Boundary Layer Flows*, eq. 1.33). The horizontal ratios scatter
  more between sites than the vertical one (they carry eddies as large as the boundary layer);
  2.5 for sigma_u, often quoted, is within that scatter.
* **Scale lengths** and spectral forms: MIL-F-8785C's low-altitude Dryden model unchanged
  (``sitl.turbulence``: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, h in ft, clipped to
  10..1000 ft); no source found gives the marine surface layer other ones.
* **JSBSim** has one knob for its low-altitude model, W20: sigma_w = 0.1 W20 and
  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4. ``jsbsim_W20`` = sigma_w / 0.1 = 12.5 u*
  gives the marine sigma_w exactly at every height; its sigma_u is then 2.45 u* at 10 ft and
  below, 2.36 u* at 10 m, 2.20 u* at 25 m (+2 % to -8.5 % of 2.4 u* over the 2-25 m a soaring
  loop flies), and its sigma_v, tied to its sigma_u by the MIL model, 16-29 % above 1.9 u*.
  ``jsbsim_scales`` is what JSBSim flies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sitl import turbulence as dryden

KAPPA = 0.4  # von Karman's constant
G = 9.81  # m/s^2, for Charnock's relation
U10_HEIGHT_M = 10.0  # the standard anemometer height the drag coefficient refers to
#: sigma / u* of the neutral surface layer (Panofsky and Dutton 1984), constant with height.
SIGMA_PER_USTAR = {"u": 2.4, "v": 1.9, "w": 1.25}
#: JSBSim's low-altitude sigma_w is 0.1 W20: the W20 that gives the marine sigma_w, per u*.
JSBSIM_W20_PER_USTAR = SIGMA_PER_USTAR["w"] / 0.1
#: Large and Pond (1981): the range of U10 (m/s) their drag law was measured over.
LARGE_POND_RANGE_MPS = (4.0, 25.0)
#: Charnock's alpha: open ocean and fetch-limited (coastal) seas.
CHARNOCK_OPEN_OCEAN = 0.011
CHARNOCK_COASTAL = 0.018


def large_pond_drag_coefficient(U10: float) -> float:
    """The neutral 10 m drag coefficient C_D over the open ocean (Large and Pond 1981):
    1.2e-3 for U10 < 11 m/s, (0.49 + 0.065 U10) 1e-3 from 11 m/s, U10 held to 4..25 m/s."""
    if not U10 >= 0:
        raise ValueError(f"U10 must be >= 0 m/s, got {U10!r}")
    lo, hi = LARGE_POND_RANGE_MPS
    U = min(max(U10, lo), hi)
    return 1.2e-3 if U < 11.0 else (0.49 + 0.065 * U) * 1e-3


def drag_law_friction_velocity(U10: float) -> float:
    """u* = sqrt(C_D) U10 with Large and Pond's C_D (m/s)."""
    return math.sqrt(large_pond_drag_coefficient(U10)) * U10


def charnock_friction_velocity(U10: float, alpha: float = CHARNOCK_OPEN_OCEAN, g: float = G) -> float:
    """u* solving U10 = (u*/kappa) ln(10 m / z0) with Charnock's z0 = alpha u*^2 / g (m/s); the
    cross-check of the drag law (rough flow: no smooth-surface term, fine above ~3 m/s)."""
    if not U10 > 0:
        return 0.0
    u = 0.035 * U10  # C_D about 1.2e-3
    for _ in range(100):  # a contraction: converges to 1e-12 in a few dozen steps
        nxt = KAPPA * U10 / math.log(U10_HEIGHT_M * g / (alpha * u * u))
        if abs(nxt - u) < 1e-12:
            return nxt
        u = nxt
    return u


def log_profile_friction_velocity(V_ref: float, z_ref: float, z0: float) -> float:
    """The log profile's own u* = kappa V_ref / ln(z_ref / z0) (m/s)."""
    return KAPPA * V_ref / math.log(z_ref / z0)


@dataclass(frozen=True)
class FrictionVelocity:
    """The friction velocity a flight's marine turbulence is scaled to, and where it came from."""

    u_star_mps: float
    source: str  # "given", "log profile", "10 m wind, Large and Pond (1981)"
    U10_mps: float | None = None
    drag_coefficient: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.u_star_mps) and self.u_star_mps >= 0):
            raise ValueError(f"friction velocity must be finite and >= 0 m/s, got {self.u_star_mps!r}")

    def record(self) -> dict[str, Any]:
        return {"friction_velocity_mps": self.u_star_mps, "source": self.source,
                "U10_mps": self.U10_mps, "drag_coefficient": self.drag_coefficient}


def friction_velocity(profile: Any, given: float | None = None) -> FrictionVelocity:
    """u* over the sea under ``profile`` (a ``sitl.wind`` profile at its configured strength):
    ``given`` if not None; a log profile's own; else from its wind at 10 m and Large and Pond."""
    from sitl.wind import LogarithmicWind

    U10 = float(profile.speed(U10_HEIGHT_M))
    if given is not None:
        return FrictionVelocity(float(given), "given", U10)
    if isinstance(profile, LogarithmicWind):
        return FrictionVelocity(log_profile_friction_velocity(profile.V_ref, profile.z_ref, profile.z0),
                                "log profile: kappa V_ref / ln(z_ref / z0)", U10)
    return FrictionVelocity(drag_law_friction_velocity(U10), "10 m wind, Large and Pond (1981) drag coefficient",
                            U10, large_pond_drag_coefficient(U10))


def marine_scales(height_m: float, u_star: float) -> dryden.DrydenScales:
    """The marine model at one height: MIL-F-8785C's low-altitude scale lengths, the neutral
    surface layer's sigmas (the same at every height)."""
    mil = dryden.low_altitude_scales(height_m, 0.0)
    return dryden.DrydenScales(L_u=mil.L_u, L_v=mil.L_v, L_w=mil.L_w,
                               sigma_u=SIGMA_PER_USTAR["u"] * u_star, sigma_v=SIGMA_PER_USTAR["v"] * u_star,
                               sigma_w=SIGMA_PER_USTAR["w"] * u_star)


def jsbsim_W20(u_star: float) -> float:
    """The W20 (m/s) given to JSBSim's MIL-spec model for the marine sigma_w: 12.5 u*."""
    return JSBSIM_W20_PER_USTAR * u_star


def jsbsim_scales(height_m: float, u_star: float) -> dryden.DrydenScales:
    """What JSBSim flies for the marine model at one height: the MIL model at ``jsbsim_W20``."""
    return dryden.low_altitude_scales(height_m, jsbsim_W20(u_star))
