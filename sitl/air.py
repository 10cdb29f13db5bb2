"""The air a plant flies in: the mean wind (profile, schedule, direction), continuous turbulence
and discrete gusts, described once (``AirSpec``) and realised per flight.

``AirSpec`` is pure and frozen: what the bridge config (or a scenario) asks for, plus
``record()``, the realisation a report stores so a flight can be replayed (seeds,
intensities, the spec's scale lengths and sigmas; for the ``marine`` intensity the friction
velocity, ``sitl.marine_turbulence``). ``PointMassAir`` is the point mass's
wind field: the wind vector and its rate along the path, ``air(t, z, climb, xp)``, which
``sitl.plants.point_mass.derivatives`` takes in place of a profile; turbulence and gusts
are piecewise linear in time over each physics step (``begin_step``), the mean wind is
exact at any t. The JSBSim glider takes the same ``AirSpec``: the mean wind and the gusts
from here, the turbulence from JSBSim's own model with the same intensity and seed.

Frame: the paper's ENU (x East, y North, z up), SI units; a direction is where the wind
comes FROM, degrees from North, clockwise (MAVLink's WIND.direction).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np

from sitl import marine_turbulence
from sitl import turbulence as dryden
from sitl.gusts import CosineGust, GustTrack
from sitl.wind import MeanWind, WindChange, WindProfile

JSBSIM_MODELS = {"milspec": 3, "tustin": 4}  # JSBSim's atmosphere/turb-type

#: JSBSim seeds its turbulence generator (C++ ``std::default_random_engine``: in libstdc++
#: ``minstd_rand0``, x <- 16807 x mod 2**31 - 1) with the seed modulo 2**31 - 1, and takes a
#: seed of 0 as 1: turbulence seeds 0 and 1 flew one realisation (measured; so do 2**31 - 1
#: and -1). Seed m - s gives the mirror image (every sample negated) of seed s.
JSBSIM_SEED_MODULUS = 2**31 - 1
JSBSIM_MULTIPLIER = 16807
#: The turbulence seeds a flight may use: each has a JSBSim seed of its own.
MAX_TURBULENCE_SEED = 2**30 - 1
#: The JSBSim seed standing for turbulence seed 0: the generator's state 2**29 draws after
#: seed 1 (16807**(2**29) mod 2**31 - 1 = 1821072732), above every other seed, so its stream
#: is seed 1's that far on (no flight draws that many: a few numbers per JSBSim step), not
#: a mirror image or a one-draw shift of a small seed's.
JSBSIM_SEED_FOR_ZERO = pow(JSBSIM_MULTIPLIER, 2**29, JSBSIM_SEED_MODULUS)


def jsbsim_randomseed(seed: int) -> int:
    """JSBSim's ``atmosphere/randomseed`` for a turbulence seed: the seed itself from 1 up
    (as it always was), and for 0, which JSBSim would take as 1, ``JSBSIM_SEED_FOR_ZERO``."""
    if not 0 <= seed <= MAX_TURBULENCE_SEED:
        raise ValueError(f"turbulence seed must be in 0 .. {MAX_TURBULENCE_SEED}, got {seed!r}")
    return seed if seed > 0 else JSBSIM_SEED_FOR_ZERO


MARINE = "marine"


@dataclass(frozen=True)
class TurbulenceSpec:
    """Dryden turbulence of one intensity: a MIL-F-8785C name (light, moderate, severe), W20 in
    m/s, or ``marine`` with the friction velocity it is scaled to (``sitl.marine_turbulence``).

    ``W20`` is what JSBSim's model is given: the intensity's, or for ``marine`` 12.5 u* (its
    sigma_w then is the marine one). ``scales(h)`` is the spec at height h, what the point
    mass flies; ``jsbsim_scales(h)`` what JSBSim's model gives there (the same but for marine).
    """

    intensity: str | float
    seed: int = 0
    reference_height_m: float = 10.0  # the point mass's filters are made for this height...
    reference_airspeed_mps: float = 15.0  # ...and airspeed (JSBSim uses the actual ones)
    jsbsim_model: str = "tustin"
    friction_velocity: marine_turbulence.FrictionVelocity | None = None  # marine only: u* and its source

    def __post_init__(self) -> None:
        if self.intensity == MARINE:
            if self.friction_velocity is None:
                raise ValueError("turbulence intensity marine needs its friction velocity")
        else:
            dryden.wind_at_20ft(self.intensity)  # raises on a bad intensity
            if self.friction_velocity is not None:
                raise ValueError(f"a friction velocity scales intensity marine only, not {self.intensity!r}")
        jsbsim_randomseed(self.seed)  # raises on a seed out of range
        if self.jsbsim_model not in JSBSIM_MODELS:
            raise ValueError(f"jsbsim_model must be one of {list(JSBSIM_MODELS)}, got {self.jsbsim_model!r}")

    @property
    def marine(self) -> bool:
        return self.intensity == MARINE

    @property
    def height_scaled(self) -> bool:
        """Whether sigma_u and sigma_v follow the height (MIL-F-8785C's low-altitude model) or
        are the same at every height (the marine surface layer)."""
        return not self.marine

    @property
    def u_star(self) -> float | None:
        return self.friction_velocity.u_star_mps if self.friction_velocity is not None else None

    @property
    def W20(self) -> float:
        if self.marine:
            return marine_turbulence.jsbsim_W20(self.u_star)
        return dryden.wind_at_20ft(self.intensity)

    def scales(self, height_m: float | None = None) -> dryden.DrydenScales:
        h = self.reference_height_m if height_m is None else height_m
        if self.marine:
            return marine_turbulence.marine_scales(h, self.u_star)
        return dryden.low_altitude_scales(h, self.W20)

    def jsbsim_scales(self, height_m: float | None = None) -> dryden.DrydenScales:
        """What JSBSim's MIL-spec model gives at ``height_m`` for this spec's W20."""
        return dryden.low_altitude_scales(self.reference_height_m if height_m is None else height_m, self.W20)

    def record(self) -> dict[str, Any]:
        out = {"intensity": self.intensity, "W20_mps": self.W20, "seed": self.seed,
               "reference_height_m": self.reference_height_m,
               "reference_airspeed_mps": self.reference_airspeed_mps,
               "scales_at_reference": self.scales().as_dict(),
               "jsbsim": {"turb_type": JSBSIM_MODELS[self.jsbsim_model], "model": self.jsbsim_model,
                          "windspeed_at_20ft_AGL_fps": self.W20 / dryden.FT,
                          "severity": dryden.severity_index(self.W20 if self.marine else self.intensity),
                          "randomseed": jsbsim_randomseed(self.seed)}}
        if self.marine:
            u = self.u_star
            ratios = marine_turbulence.SIGMA_PER_USTAR
            out["marine"] = dict(self.friction_velocity.record(), sigma_per_u_star=dict(ratios),
                                 **{f"sigma_{c}_mps": ratios[c] * u for c in dryden.COMPONENTS})
            out["jsbsim"]["scales_at_reference"] = self.jsbsim_scales().as_dict()
        return out


@dataclass(frozen=True)
class AirSpec:
    """Everything about the air of one flight but the plant: mean wind, turbulence, gusts."""

    mean: MeanWind
    turbulence: TurbulenceSpec | None = None
    gusts: tuple[CosineGust, ...] = field(default_factory=tuple)

    @property
    def plain(self) -> bool:
        """The paper's air exactly: a steady profile from the North, nothing else. The plants
        then fly their original code path, bit for bit."""
        return self.mean.steady and self.mean.from_deg == 0.0 and self.turbulence is None and not self.gusts

    def record(self) -> dict[str, Any]:
        return {"mean_wind": self.mean.describe(),
                "turbulence": self.turbulence.record() if self.turbulence else None,
                "gusts": [dict(vars(g)) for g in self.gusts]}


def air_spec_from_config(profile: WindProfile, config: dict[str, Any], dt: float) -> AirSpec:
    """The ``AirSpec`` of a validated bridge config (sections ``wind_schedule``, ``turbulence``,
    ``gusts``); ``dt`` is the plant's physics step (a scheduled step is a ramp over it)."""
    sched = config["wind_schedule"]
    changes = tuple(WindChange(e["at_s"], q, e[q], e["over_s"])
                    for e in sched["events"] for q in ("W0", "V_ref", "zm", "from_deg") if e.get(q) is not None)
    mean = MeanWind(profile, sched["from_deg"], changes, min_ramp_s=dt)
    t = config["turbulence"]
    turbulence = None
    if t["intensity"] not in ("none", 0.0):
        # marine: u* from the mean profile as configured (its strength at t = 0), or as given
        fv = (marine_turbulence.friction_velocity(profile, t.get("friction_velocity_mps"))
              if t["intensity"] == MARINE else None)
        turbulence = TurbulenceSpec(t["intensity"], t["seed"], t["reference_height_m"],
                                    t["reference_airspeed_mps"], t["jsbsim_model"], fv)
    gusts = tuple(CosineGust(**g) for g in config["gusts"])
    return AirSpec(mean, turbulence, gusts)


def _intensity_base(height_m: float) -> float:
    """0.177 + 0.000823 h (h in ft, clipped to the model's range): sigma_u / sigma_w = base^-0.4."""
    h = min(max(height_m / dryden.FT, dryden.MIN_HEIGHT_FT), dryden.MAX_HEIGHT_FT)
    return 0.177 + 0.000823 * h


class PointMassAir:
    """The point mass's wind: ``air(t, z, climb, xp)`` gives the wind vector (E, N, U) and
    its rate of change along the path at time t, what the general point-mass equations need.

    Mean wind: W(z, t) = A f(z - c) from ``MeanWind``, so along the path
    dW/dt = dW/dz zdot + dA/dt f - dc/dt dW/dz, and a veering direction adds W dchi/dt.
    Turbulence (``sitl.turbulence.DrydenTurbulence``, filters made once for the reference
    height and airspeed; for the MIL intensities u and v scaled by sigma_u(z) / sigma_u(reference)
    so the intensity follows the height, for ``marine`` the same at every height) and gusts
    are sampled at each physics step and held linear over it.
    """

    def __init__(self, spec: AirSpec, dt: float) -> None:
        self.spec = spec
        self.mean = spec.mean
        self.shape = spec.mean.shape
        self.dt = dt
        t = spec.turbulence
        self.turbulence = (dryden.DrydenTurbulence(t.scales(), t.reference_airspeed_mps, dt, t.seed)
                           if t is not None else None)
        # sigma_u(z) / sigma_u(reference) = (base_ref / base(z))^0.4 for MIL; None: 1 (marine)
        self._base_ref = (_intensity_base(t.reference_height_m) if t is not None and t.height_scaled
                          else None)
        # a steady mean wind: its strength and direction once (the common case, cheaper per stage)
        A, _, _, _, chi, _ = self.mean.quantities(0.0)
        self._steady = (A, math.sin(chi), math.cos(chi)) if self.mean.steady else None
        self.tracks = [GustTrack(g) for g in spec.gusts]
        self._t0 = 0.0
        self._now = (0.0, 0.0, 0.0)  # extra wind (turbulence + gusts) at the step's start
        self._rate = (0.0, 0.0, 0.0)
        if self.turbulence is not None:
            self.turbulence.step()  # the filters' output at t = 0 (at rest: zero)

    # --- per physics step -------------------------------------------------------------
    def _turbulence_enu(self, t: float, z: float) -> tuple[float, float, float]:
        u, v, w = self.turbulence.step()
        if self._base_ref is not None:
            scale = (self._base_ref / _intensity_base(z)) ** 0.4  # sigma_u(z) / sigma_u(reference)
            u, v = u * scale, v * scale
        if self._steady is not None:
            _, sin_chi, cos_chi = self._steady
        else:
            chi = self.mean.quantities(t)[4]
            sin_chi, cos_chi = math.sin(chi), math.cos(chi)
        # u along where the mean wind blows TO: -(sin chi, cos chi); v to its right
        bE, bN = -sin_chi, -cos_chi
        return u * bE + v * bN, u * bN - v * bE, -w

    def begin_step(self, t: float, state: Any, dt: float) -> None:
        """Sample the turbulence and gusts at t + dt; over [t, t + dt] they are linear."""
        x, y, z, V = (float(state[i]) for i in range(4))
        E = N = U = 0.0
        if self.turbulence is not None:
            E, N, U = self._turbulence_enu(t + dt, z)
        for track in self.tracks:
            track.advance(t, x, y, V, dt)
            gE, gN, gU = track.value()
            E, N, U = E + gE, N + gN, U + gU
        now = self.extra(t)
        self._t0 = t
        self._now = now
        self._rate = ((E - now[0]) / dt, (N - now[1]) / dt, (U - now[2]) / dt)

    def extra(self, t: float) -> tuple[float, float, float]:
        """Turbulence plus gusts (E, N, U) at t within the current step."""
        s = t - self._t0
        (a, b, c), (ra, rb, rc) = self._now, self._rate
        return a + s * ra, b + s * rb, c + s * rc

    # --- what the equations and the reports ask -----------------------------------------
    def air(self, t: float, z: Any, climb: Any, xp: ModuleType | Any = np) -> tuple[Any, ...]:
        """(wE, wN, wU, dwE/dt, dwN/dt, dwU/dt) at time t and height z, the glider climbing
        through the air at ``climb`` = V sin(gamma) (m/s); rates along the flight path."""
        s = t - self._t0
        (eE, eN, eU), (rE, rN, rU) = self._now, self._rate
        eE, eN, eU = eE + s * rE, eN + s * rN, eU + s * rU
        if self._steady is not None:
            A, sin_chi, cos_chi = self._steady
            W = A * self.shape.speed(z, xp=xp)
            W_dot = A * self.shape.gradient(z, xp=xp) * (climb + eU)
            return (-W * sin_chi + eE, -W * cos_chi + eN, eU,
                    -W_dot * sin_chi + rE, -W_dot * cos_chi + rN, rU)
        # the step's last stage (t = its end) takes the rates of the step, not of the next one
        A, A_rate, c, c_rate, chi, chi_rate = self.mean.quantities(t, s >= 0.75 * self.dt)
        f = self.shape.speed(z - c, xp=xp)
        fz = self.shape.gradient(z - c, xp=xp)
        W = A * f
        W_z = A * fz
        W_dot = W_z * (climb + eU) + A_rate * f - c_rate * W_z
        sn, co = math.sin(chi), math.cos(chi)
        return (-W * sn + eE, -W * co + eN, eU,
                -W_dot * sn - W * chi_rate * co + rE, -W_dot * co + W * chi_rate * sn + rN, rU)

    def wind_vector(self, t: float, z: float) -> tuple[float, float, float]:
        """The total wind (E, N, U) at t and height z, m/s (for the reported state)."""
        mE, mN = self.mean.vector(t, z)
        eE, eN, eU = self.extra(t)
        return mE + eE, mN + eN, eU
