"""The soaring controller: a periodic bank law, a shear locator and cycle-rate extremum seeking.

Three layers, each fed only by what the vehicle measures (height, climb rate, airspeed,
heading, and the wind: the WIND message's speed and direction, or with ``wind.source:
triangle`` each frame's ground velocity less its air velocity, ``companion.wind_triangle``,
which does not lag as an autopilot's wind estimate does):

1. the bank law, every step: the S-cycle law (``companion.soaring_law``, ``form:
   s-cycle``) or the loiter law (``companion.loiter_law``, ``form: loiter``), a loop flown
   always turning one way with its height locked to the heading.
2. ``companion.shear``: the height of the steepest measured wind gradient; the law's zc
   (the S-cycle's switching height, the loiter's mid height) is put ``shear_offset_m``
   above it and follows it with ``zc_time_constant_s``. No estimate (no interior peak,
   e.g. a logarithmic profile) keeps the configured zc.
3. ``companion.cycle_esc``: once per cycle (``companion.cycles``) a perturbation ESC
   moves the adapted parameters (a correction added to zc, and/or law gains such as
   psi_t or bank_max) up the gradient of the cycle's **safety margin**

       J = z_min - w_V max(0, V_safe - V_min) + w_e min(0, delta_e)

   (m): the least height of the cycle above the sea, less a penalty for flying it below
   a safe airspeed, less a penalty for losing energy over it. It does not reward the
   zoom-and-dive failure: a zoom ends slow (V_min falls) and its dive ends low (z_min
   falls), and energy gained beyond neutral earns nothing, so the optimum is the lowest-
   risk energy-neutral cycle rather than the most energetic one.

``step(t, sample) -> phi`` (rad, the paper's sign), like the ESCs' ``step(t, J)``; no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from companion.cycle_esc import CycleESC, CycleEscSettings
from companion.cycles import CycleDetector, CycleSummary
from companion.loiter_law import LoiterLawParams, PathAngleRate, loiter_bank
from companion.shear import ShearLocator
from companion.soaring_law import BankLawParams, bank_law, heading_to_wind
from companion.wind_triangle import MeanWindDirection, triangle_wind, wind_toward

WIND_SOURCES = ("message", "triangle")
FORMS = ("s-cycle", "loiter")

ADAPTABLE = ("zc", "psi_t", "bank_max", "kz", "kg", "kp")


@dataclass(frozen=True)
class MarginObjective:
    """The cycle's safety margin (m); see the module docstring."""

    safe_airspeed: float = 8.0  # m/s
    airspeed_weight: float = 1.0  # m of margin per m/s below safe_airspeed
    energy_weight: float = 1.0  # m of margin per m of energy lost over the cycle

    def __call__(self, c: CycleSummary) -> float:
        return (c.z_min - self.airspeed_weight * max(0.0, self.safe_airspeed - c.V_min)
                + self.energy_weight * min(0.0, c.delta_e))


@dataclass(frozen=True)
class ShearSettings:
    offset_m: float = 3.0
    zc_time_constant_s: float = 0.5
    zc_min: float = 3.0
    zc_max: float = 20.0
    locator: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class WindSettings:
    """Where the controller's wind comes from: the WIND ``message`` (an estimator's output, lagging),
    or the wind ``triangle`` of each frame (``companion.wind_triangle``; the message when the
    frame has no ground velocity). The heading reference is the direction of the wind vector
    low-passed with ``direction_tau_s`` (0: each frame's own)."""

    source: str = "message"
    direction_tau_s: float = 0.0

    def __post_init__(self) -> None:
        if self.source not in WIND_SOURCES:
            raise ValueError(f"soaring wind source must be one of {WIND_SOURCES}, got {self.source!r}")


@dataclass(frozen=True)
class AdaptationSettings:
    parameters: tuple[str, ...]  # names in ADAPTABLE; "zc" adapts a correction added to zc
    esc: CycleEscSettings
    objective: MarginObjective = MarginObjective()
    warmup_cycles: int = 1  # cycles flown before the first update (the start transient)


class SoaringController:
    """Bank law + shear locator + cycle ESC, stepped on measured samples."""

    def __init__(self, law: BankLawParams, shear: ShearSettings | None = None,
                 adaptation: AdaptationSettings | None = None, cycle_hysteresis_m: float = 1.5,
                 cycle_max_period_s: float = 20.0, wind: WindSettings | None = None,
                 loiter: LoiterLawParams | None = None) -> None:
        """``law`` is the S-cycle law, and its zc the height flown until the locator has an
        estimate; with ``loiter`` given, the loiter law flies instead, about that same zc."""
        self.law = law
        self.loiter = loiter
        self.gamma_rate = PathAngleRate(loiter.gamma_rate_tau_s if loiter is not None else 0.1)
        self.wind = wind or WindSettings()
        self.wind_direction = MeanWindDirection(self.wind.direction_tau_s)
        self.shear = shear
        self.locator = ShearLocator(**shear.locator) if shear is not None else None
        self.adaptation = adaptation
        self.cycles = CycleDetector(cycle_hysteresis_m, cycle_max_period_s)
        self.esc: CycleESC | None = None
        if adaptation is not None:
            unknown = [p for p in adaptation.parameters if p not in ADAPTABLE]
            if unknown:
                raise ValueError(f"soaring adaptation: unknown parameter {unknown[0]!r}; adaptable: {ADAPTABLE}")
            if loiter is not None and tuple(adaptation.parameters) != ("zc",):
                raise ValueError("soaring adaptation: the loiter law adapts zc only (its mid height), got "
                                 f"{list(adaptation.parameters)}")
            theta0 = [0.0 if p == "zc" else getattr(law, p) for p in adaptation.parameters]
            self.esc = CycleESC(theta0, adaptation.esc)
        self.dither = 0.0  # the envelope's bumpless hand-back needs it; this law has none
        self.zc = law.zc
        self._t: float | None = None
        self.last_cycle: CycleSummary | None = None
        self.last_J = math.nan
        self.history: list[dict[str, float]] = []  # one row per closed cycle
        self._set_flown()

    @property
    def form(self) -> str:
        """The bank law flown: ``s-cycle`` or ``loiter`` (``FORMS``)."""
        return "loiter" if self.loiter is not None else "s-cycle"

    # -- the parameters flown now ---------------------------------------------------------
    def _set_flown(self) -> None:
        """The law flown until the next cycle: the configured one with the ESC's values in it."""
        adapted = dict(zip(self.adaptation.parameters, self.esc.theta())) if self.esc is not None else {}
        self._zc_correction = adapted.pop("zc", 0.0)
        self._flown_law = BankLawParams(**{**{n: getattr(self.law, n) for n in BankLawParams.names()}, **adapted})

    def _zc_target(self) -> float:
        base = self.law.zc
        if self.locator is not None and self.locator.height is not None:
            base = self.locator.height + self.shear.offset_m
        target = base + self._zc_correction
        if self.shear is not None:
            target = min(max(target, self.shear.zc_min), self.shear.zc_max)
        return target

    # -- the controller API --------------------------------------------------------------
    def reset(self) -> None:
        """Start again from the configured law (a vehicle reboot); learned values are kept."""
        self.cycles.reset()
        self.wind_direction.reset()
        self.gamma_rate.reset()
        self._t = None

    def hold(self, phi_hat: Any) -> None:
        """No integrator to hold: the law is static between cycles."""

    def step(self, t: float, sample: Any) -> float:
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        north, east = self._wind(sample)
        if self.locator is not None and math.isfinite(north):
            self.locator.update(t, sample.z, math.hypot(north, east))
        target = self._zc_target()
        if self.shear is not None and dt > 0:
            self.zc += (target - self.zc) * min(1.0, dt / self.shear.zc_time_constant_s)
        else:
            self.zc = target
        cycle = self.cycles.update(t, sample.z, sample.V, sample.phi)
        if cycle is not None:
            self._on_cycle(cycle)
        wind_from = self.wind_direction.update(t, north, east)
        psi_w = heading_to_wind(sample.psi, wind_from if math.isfinite(wind_from) else 0.0)
        if self.loiter is not None:
            gamma_rate = self.gamma_rate.update(t, sample.gamma)
            return float(loiter_bank(self.loiter, self.zc, sample.z, sample.V, sample.gamma, gamma_rate, psi_w))
        return float(bank_law(self._flown_law, sample.z, sample.gamma, psi_w, sample.V, zc=self.zc))

    def _wind(self, sample: Any) -> tuple[float, float]:
        """This frame's wind (north, east, blowing TO; NaN when there is none) from the configured source."""
        if self.wind.source == "triangle":
            v_north, v_east = getattr(sample, "v_north", math.nan), getattr(sample, "v_east", math.nan)
            if math.isfinite(v_north) and math.isfinite(v_east):
                return triangle_wind(sample.V, sample.gamma, sample.psi, v_north, v_east)
        speed, frm = getattr(sample, "wind_speed", math.nan), getattr(sample, "wind_from", math.nan)
        if not math.isfinite(speed):
            return math.nan, math.nan
        return wind_toward(speed, frm if math.isfinite(frm) else 0.0)

    def _on_cycle(self, cycle: CycleSummary) -> None:
        self.last_cycle = cycle
        row: dict[str, float] = {"cycle": cycle.index, "t": cycle.t_end, "zc": self.zc,
                                 "shear_m": self.locator.height if self.locator and self.locator.height
                                 is not None else math.nan}
        if self.adaptation is not None and self.esc is not None:
            J = self.adaptation.objective(cycle)
            self.last_J = J
            row["J"] = J
            if cycle.index >= self.adaptation.warmup_cycles:
                self.esc.update(J)
            self._set_flown()
            for name, value in zip(self.adaptation.parameters, self.esc.theta_hat):
                row[f"{name}_hat"] = value
        self.history.append(row)

    @property
    def components(self) -> dict[str, float]:
        """What to log: zc flown, the shear estimate, the adapted values, the last J."""
        out = {"zc": self.zc, "J": self.last_J}
        if self.locator is not None:
            out["shear_m"] = self.locator.height if self.locator.height is not None else math.nan
        if self.esc is not None:
            for name, value in zip(self.adaptation.parameters, self.esc.theta_hat):
                out[f"{name}_hat"] = value
        return out
