"""The model-based soaring controller: loops planned from the airframe and the wind it measured, tracked against the gusts.

Config ``controller: cycle`` (the product's soaring controller). Its parts, each fed only by
what the vehicle measures and by the airframe section (``companion.airframe``: numbers a user
knows):

1. the wind (``companion.wind_source``): each frame's wind vector, from the WIND message or
   the wind triangle, and the heading against the mean wind, the loops' phase;
2. the wind profile (``companion.wind_profile``): W(z) fitted to the measured (height, wind)
   samples over a forgetting window; before the first trusted fit the plan uses a prior, a
   logarithmic boundary layer through the wind measured where the vehicle handed over
   (``prior_roughness_m``);
3. the planner (``companion.cycle_plan`` beside the loop in ``companion.plan_worker``): a
   family of periodic loops on the airframe's point-mass model in that profile, re-planned
   every ``replan_s`` from the newest trusted fit and the drag factor the adaptation found;
4. the tracker (``companion.cycle_tracker``): at 50 Hz, the bank that keeps the glider on the
   member of the family its energy matches, at the phase its heading gives;
5. the adaptation (``companion.drag_estimate``): the drag the airframe actually flies with,
   from the energy it measures against the work the fitted wind did, scaling the polar the
   planner uses.

6. the sea guard (``companion.sea_guard``, ``cycle.guard``): wings level when the airframe's
   model predicts that the recovery would otherwise bottom too near the sea. It never acts in a
   flight that stays clear of it; without it the point mass struck the sea at the first switch
   from the prior's tall loop to the fit's (docs/results/cycle.md).

A new plan whose most robust loop carries less than ``planner.accept_k_share`` of the drag
reserve of the loop flown is refused once (a fit thrown by the gusts); the next one is taken.

Until the first plan lands (``planner.latency_s`` of vehicle time after the hand-over) it holds
the bank the vehicle flies. ``take_records`` hands out a ``plan`` record for every family
adopted (its loop's shape, the profile it was planned in, the solve's time) and a ``fit``
record for every fit requested. ``step(t, sample) -> Command``; no I/O but the planner's
child process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Mapping

from companion.airframe import AIRFRAME_SCHEMA, Airframe
from companion.controller import Command, Record
from companion.cycle_plan import CycleFamily, PlanParams, planner_values, symbolic_profile
from companion.cycle_tracker import TrackerParams, track
from companion.drag_estimate import DragEstimate, DragParams
from companion.plan_worker import PlanWorker
from companion.schema import ConfigError, from_section, param, schema_of, validate
from companion.sea_guard import GuardParams, SeaGuard
from companion.telemetry import Telemetry
from companion.wind_profile import FORMS as FIT_FORMS
from companion.wind_profile import LogProfile, WindFitSettings, WindProfileEstimator
from companion.wind_source import WindParams, WindSource
from companion.wind_triangle import speed_and_from

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, kw_only=True)
class PlannerParams:
    """The config section ``cycle.planner``: where and how often the loops are planned."""

    mode: str = param("process", choices=("process", "inline"),
                      doc="solve in a child process beside the 50 Hz loop, or inline (offline flights, tests)")
    latency_s: float = param(1.0, minimum=0.0, maximum=30.0,
                             doc="a plan asked for at vehicle time t takes effect at t + this, s")
    wait: bool = param(True, doc="at that time, wait for a solve still running (lockstep and offline: runs "
                                 "repeat); false (real time): fly the previous plan and count it late")
    replan_s: float = param(30.0, minimum=1.0, doc="re-plan from the newest trusted fit this often, s")
    accept_k_share: float = param(0.5, minimum=0.0, maximum=1.0,
                                  doc="a plan whose loop's drag reserve k is below this share of the flown one's is "
                                      "refused once (0: every plan is taken)")
    prior_roughness_m: float = param(0.03, minimum=1e-5, maximum=1.0,
                                     doc="the first plan's prior: a log layer of this roughness length through "
                                         "the wind measured at hand-over, m")


@dataclass(frozen=True, kw_only=True)
class FitParams:
    """The config section ``cycle.fit``: the wind profile the planner plans in (``companion.wind_profile``)."""

    form: str = param("auto", choices=("auto",) + FIT_FORMS,
                      doc="the profile's form: auto (the best by BIC) or logistic, log, monotone")
    window_s: float = param(180.0, minimum=10.0, doc="the forgetting window of the samples, s")
    min_visits: int = param(4, minimum=1, doc="passes through a height bin before it counts")
    first_min_visits: int = param(2, minimum=1,
                                  doc="... for the first fit, which replaces the prior (any trusted fit is better)")


CYCLE_SCHEMA = {
    "plan": schema_of(PlanParams),
    "track": schema_of(TrackerParams),
    "planner": schema_of(PlannerParams),
    "fit": schema_of(FitParams),
    "wind": schema_of(WindParams),
    "adaptation": schema_of(DragParams),
    "guard": schema_of(GuardParams),
}


def validate_cycle(data: Any, prefix: str = "cycle.", source: str | None = None) -> dict[str, Any]:
    out = validate(data, CYCLE_SCHEMA, prefix, source)
    if out["planner"]["replan_s"] <= out["planner"]["latency_s"]:
        raise ConfigError(f"{prefix}planner.replan_s", f"{out['planner']['replan_s']} must exceed "
                          f"planner.latency_s {out['planner']['latency_s']}", source)
    return out


class CycleSoaringController:
    """Wind source + profile fit + planner + tracker + drag adaptation, stepped on measured samples."""

    kind = "cycle"

    def __init__(self, airframe: Airframe, plan: PlanParams = PlanParams(), track_params: TrackerParams =
                 TrackerParams(), planner: PlannerParams = PlannerParams(), fit: FitParams = FitParams(),
                 wind: WindParams = WindParams(source="message", direction_tau_s=36.5),
                 guard: GuardParams = GuardParams(), adaptation: DragParams = DragParams()) -> None:
        self.airframe = airframe
        self.track_params = track_params
        self.planner_params = planner
        self.fit_params = fit
        self.wind = WindSource(wind)
        self.estimator = WindProfileEstimator(WindFitSettings(window_s=fit.window_s, form=fit.form,
                                                              min_visits=fit.min_visits))
        self._first_fit_settings = replace(self.estimator.settings, min_visits=fit.first_min_visits)
        forms = ("log",) + (FIT_FORMS if fit.form == "auto" else (fit.form,))  # the prior's, then the fit's
        self.worker = PlanWorker(airframe, plan, planner.mode, planner.latency_s, planner.wait,
                                 tuple(dict.fromkeys(forms)))
        self.drag = DragEstimate(adaptation, airframe)
        self.guard = SeaGuard(guard, airframe)
        self.family: CycleFamily | None = None
        self.profile: Any = None  # the profile the family was planned in
        self._asked: tuple[float, str, list[float], float, str] | None = None  # the request in flight
        self._next_plan_t: float | None = None
        self._fit_check_t = -math.inf  # on the prior's plan: look for a trusted fit every second
        self._origin = ""  # where the plan flown came from: prior or fit
        self._refused = False  # the last plan was refused (the next is taken whatever its k)
        self._records: list[Record] = []
        self._reference: dict[str, float] = {}
        self.plans = 0

    # -- the contract -----------------------------------------------------------------------
    def hold(self, phi_hat: Any) -> None:
        """No integrator: the tracker is static between plans."""

    def reset(self) -> None:
        """A gap in the telemetry: the heading's mean wind and the drag window restart; the plan stays."""
        self.wind.reset()
        self.drag.reset()

    def retime(self, dt: float) -> None:
        """Nothing is discretised on the frame period."""

    def take_records(self) -> list[Record]:
        out, self._records = self._records, []
        return out

    @property
    def components(self) -> Mapping[str, float]:
        ref = self._reference
        return {"zc": ref.get("z", math.nan), "level": ref.get("level", math.nan),
                "k": self.family.k_nominal if self.family is not None else math.nan,
                "drag": self.drag.factor}

    def step(self, t: float, sample: Telemetry) -> Command:
        north, east = self.wind.measure(sample)
        psi_w = self.wind.heading(t, sample, north, east)
        self.estimator.update(t, sample.z, north, east)
        self._plan(t, sample, north, east)
        if self.family is None:
            return Command(self._level_turn(sample.V))
        theta = psi_w % TWO_PI
        bank, self._reference = track(self.family, self.track_params, theta, sample.z, sample.V, sample.gamma,
                                      self.airframe.bank_max, self.airframe.gravity)
        self.drag.update(t, sample, theta, self.profile)
        engaged = self.guard.engagements
        if self.guard.check(self.profile, sample.z, sample.V, sample.gamma, theta, sample.phi):
            if self.guard.engagements > engaged:
                self._records.append(Record("guard", t, {"guard.zb": self.guard.last_bottom},
                                            {"z": sample.z, "V": sample.V, "gamma": sample.gamma},
                                            f"sea guard: the recovery would bottom at {self.guard.last_bottom:.2f} m "
                                            f"(z {sample.z:.1f} m, V {sample.V:.1f} m/s, gamma "
                                            f"{math.degrees(sample.gamma):.0f} deg): wings level"))
            return Command(0.0)
        return Command(bank)

    def _level_turn(self, V: float) -> float:
        """Before the first plan: the bank at which the held lift neither climbs nor sinks (at most 45 deg),
        turning the loops' way (left), so a fast glider does not zoom away its energy meanwhile."""
        n = float(self.airframe.load_factor(V))
        return min(math.acos(1.0 / n), math.radians(45.0)) if n > 1.0 else 0.0

    def close(self) -> None:
        self.worker.close()

    def summary(self) -> Mapping[str, Any]:
        """Plans adopted, the solves' wall time (median, p99, max; late and failed ones), the drag factor."""
        return {"plans": self.plans, "solves": self.worker.stats.as_dict(), "drag_factor": self.drag.factor,
                "drag_raw": self.drag.raw, "guard_engagements": self.guard.engagements}

    # -- planning -----------------------------------------------------------------------------
    def _plan(self, t: float, sample: Telemetry, north: float, east: float) -> None:
        answered, family = self.worker.poll(t)
        if answered:
            self._adopt(t, family)
        from_prior = self.family is None or self._origin == "prior"
        if self.worker.busy or (not from_prior and self._next_plan_t is not None and t < self._next_plan_t):
            return
        if from_prior and self._asked is None and self.family is not None and t < self._fit_check_t:
            return
        request = self._profile_to_plan(t, sample, north, east)
        if request is None:
            return
        form, values, origin = request
        if origin == "prior" and self.family is not None:
            return
        drag = self.drag.factor
        if self.worker.request(t, form, values, drag):
            self._asked = (t, form, values, drag, origin)
            self._next_plan_t = t + self.planner_params.replan_s

    def _profile_to_plan(self, t: float, sample: Telemetry, north: float,
                         east: float) -> tuple[str, list[float], str] | None:
        """(form, values, where from) of the profile to plan in now: the newest trusted fit, else the prior."""
        self._fit_check_t = t + 1.0
        fit = self.estimator.fit(settings=self._first_fit_settings if self._origin != "fit" else None)
        if fit is not None:
            form, values = planner_values(fit.profile)
            self._records.append(Record("fit", t, {"fit.z_lo": fit.z_low, "fit.z_hi": fit.z_high,
                                                   "fit.rms": fit.rms_mps},
                                        {"form": form, "values": values, "parameters": dict(fit.parameters),
                                         "sd": dict(fit.sd), "samples": fit.samples},
                                        f"wind fit {fit.form} {_numbers(fit.parameters)} over "
                                        f"z {fit.z_low:.1f}..{fit.z_high:.1f} m"))
            return form, values, "fit"
        if self.family is not None:
            return None  # keep the plan we have until a fit is trusted
        speed, _ = speed_and_from(north, east)
        if not math.isfinite(speed) or speed <= 0.0 or sample.z <= 0.0:
            return None
        z0 = self.planner_params.prior_roughness_m
        z_here = max(sample.z, 2.0 * z0)
        prior = LogProfile(speed * math.log(10.0 / z0) / math.log(z_here / z0), z0)
        form, values = planner_values(prior)
        return form, values, "prior"

    def _adopt(self, t: float, family: CycleFamily | None) -> None:
        asked = self._asked
        self._asked = None
        if asked is None:
            return
        t_asked, form, values, drag, origin = asked
        if family is None:
            self._records.append(Record("plan", t, {"plan.ok": 0.0}, {"form": form, "origin": origin},
                                        f"plan from the {origin} ({form}) found no loop; flying the previous"))
            return
        if (self.family is not None and self._origin == "fit" and not self._refused
                and family.k_nominal < self.planner_params.accept_k_share * self.family.k_nominal):
            self._refused = True
            self._records.append(Record("plan", t, {"plan.ok": 0.0, "plan.k": family.k_nominal},
                                        {**family.summary(), "form": form, "origin": origin, "refused": True},
                                        f"plan from the {origin} ({form}) refused: its loop's k {family.k_nominal:.2f} "
                                        f"is below {self.planner_params.accept_k_share:g} of the flown "
                                        f"{self.family.k_nominal:.2f}; flying the previous (the next is taken)"))
            return
        self._refused = False
        self.family = family
        self._origin = origin
        self.profile = symbolic_profile(form, values)
        self.plans += 1
        s = family.summary()
        self._records.append(Record(
            "plan", t, {"plan.k": s["k"], "plan.T": s["period_s"], "plan.zmin": s["z_min_m"],
                        "plan.zmax": s["z_max_m"], "plan.drag": drag},
            {**s, "form": form, "values": values, "origin": origin, "asked_t": t_asked, "drag_factor": drag},
            f"plan {self.plans} from the {origin} ({form}): loop k={s['k']:.2f} T={s['period_s']:.1f}s "
            f"z {s['z_min_m']:.1f}..{s['z_max_m']:.1f} m V {s['V_min_mps']:.1f}..{s['V_max_mps']:.1f} m/s, "
            f"{s['members']} members, drag x{drag:.2f}, solved in {s['solve_s']:.2f} s"))


def _numbers(values: Mapping[str, float]) -> str:
    return " ".join(f"{k}={v:.3g}" for k, v in values.items())


def build_cycle(config: dict[str, Any]) -> CycleSoaringController:
    """The controller a validated config describes (sections ``airframe`` and ``cycle``)."""
    section = config["cycle"]
    return CycleSoaringController(
        Airframe.from_config(config["airframe"]), from_section(PlanParams, section["plan"]),
        from_section(TrackerParams, section["track"]), from_section(PlannerParams, section["planner"]),
        from_section(FitParams, section["fit"]), from_section(WindParams, section["wind"]),
        from_section(GuardParams, section["guard"]), from_section(DragParams, section["adaptation"]))


__all__ = ["AIRFRAME_SCHEMA", "CYCLE_SCHEMA", "CycleSoaringController", "build_cycle", "validate_cycle"]
