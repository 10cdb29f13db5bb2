"""Controller set-ups: the schema of the esc1/esc2/soar/disturbance sections and the builders.

One place turns a validated config section into a controller, for the companion that
flies over MAVLink and for the offline runs alike. ``build_controller`` gives the one
interface the companion flies: ``step(t, sample) -> bank`` (rad, the paper's sign),
``dither``, ``hold(phi_hat)``, ``reset()``, ``components`` and ``last_J``. The paper's
ten ESC set-ups ship as presets (``companion/presets/caseN-escM.yaml``), the soaring
controller as ``companion/presets/soar.yaml``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
from typing import Any

from companion.cycle_esc import CycleEscSettings
from companion.esc import AugmentedESC, ClassicESC
from companion.objective import OBJECTIVES, UniformDisturbance
from companion.loiter_law import LiftModel, LoiterLawParams
from companion.pitch import PITCH_SCHEMA, schedule_from_config
from companion.soaring import ADAPTABLE, FORMS, AdaptationSettings, MarginObjective, ShearSettings, SoaringController, WindSettings
from companion.soaring_law import BankLawParams, heading_to_wind
from companion.wind_rate import WindRateEstimator
from companion.schema import ConfigError, Field, load_yaml, merge, validate

# Keys both structures share: the dither a sin(omega t), the demodulation
# b sin(omega t + phase) and the initial estimate.
PERTURBATION_SCHEMA = {
    "omega": Field(float, minimum=1e-6, doc="dither frequency, rad/s"),
    "a": Field(float, minimum=0.0, doc="dither amplitude, rad"),
    "b": Field(float, doc="demodulation amplitude"),
    "phase": Field(float, doc="demodulation phase, rad: b sin(omega t + phase)"),
    "phi_hat0": Field(float, default=0.0, doc="initial bank estimate, rad (the paper does not give it)"),
}

ESC1_SCHEMA = {
    **PERTURBATION_SCHEMA,
    "k": Field(float, doc="integrator gain k_1 (> 0 maximises J)"),
    "h": Field(float, minimum=1e-9, doc="high-pass corner s/(s+h), rad/s"),
    "lowpass": Field(float, default=None, minimum=1e-9, doc="optional low-pass corner wl/(s+wl), rad/s"),
}

ESC2_SCHEMA = {
    **PERTURBATION_SCHEMA,
    "k2": Field(float, doc="Block 2 gain"),
    "c1": Field(float, minimum=1e-9, doc="Block 2 resonance, rad/s"),
    "c2": Field(float, doc="Block 2 phase, rad"),
    "c3": Field(float, doc="Block 1 notch, rad/s"),
    **{name: Field(float, minimum=1e-9, doc="Block 1 pole, rad/s (must be stable)") for name in ("c4", "c5", "c6")},
}

DISTURBANCE_SCHEMA = {
    "fraction": Field(float, default=0.0, minimum=0.0, maximum=0.99,
                      doc="uniform measurement disturbance, fraction of J (case 5: 0.05)"),
    "seed": Field(int, default=0, doc="random seed of the disturbance"),
}

def _adaptable_list(value: list) -> str | None:
    unknown = [v for v in value if v not in ADAPTABLE]
    if unknown:
        return f"unknown parameter {unknown[0]!r}; adaptable: {', '.join(ADAPTABLE)}"
    if len(set(value)) != len(value):
        return "a parameter is named twice"
    return None


def _numbers(value: list) -> str | None:
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
        return f"expected a list of finite numbers, got {value!r}"
    return None


SOAR_SCHEMA = {
    "form": Field(str, default="s-cycle", choices=FORMS,
                  doc="the bank law: the S-cycle law (law) or the loiter law (loiter), companion/loiter_law.py"),
    # Required when form is loiter (validate_controller names a missing key); no defaults:
    # the shipped values are offline-tuned and live in the soar-loiter preset.
    "loiter": {
        "amplitude_m": Field(float, default=None, minimum=0.1, doc="half the reference loop's height range, m"),
        "bottom_heading": Field(float, default=None,
                                doc="heading against the wind at the loop's lowest point, rad (0: across it)"),
        "climb_angle": Field(float, default=None, minimum=0.0, doc="the reference path angle's amplitude, rad"),
        "kz": Field(float, default=None, minimum=0.0, doc="path angle per m below the reference height, rad/m"),
        "max_path_angle": Field(float, default=None, minimum=0.0, maximum=math.pi / 2,
                                doc="the reference path angle's limit, rad"),
        "bank_mid": Field(float, default=None, minimum=0.0, maximum=math.pi / 2,
                          doc="bank on the reference path angle, rad"),
        "k_gamma": Field(float, default=None, minimum=0.0, doc="bank per rad of path angle above the reference"),
        "k_gamma_rate": Field(float, default=None, minimum=0.0, doc="bank per rad/s of path-angle rate, s"),
        "bank_min": Field(float, default=None, minimum=0.0, maximum=math.pi / 2, doc="least bank, rad"),
        "bank_max": Field(float, default=None, minimum=0.0, maximum=math.pi / 2, doc="greatest bank, rad"),
        "top_airspeed": Field(float, default=0.0, minimum=0.0,
                              doc="cap the loop's height so the energy reaches its top at this airspeed, m/s "
                                  "(0: no cap)"),
        "turn": Field(int, default=1, choices=(1, -1), doc="1: loop to the left, -1: to the right"),
        "gamma_rate_tau_s": Field(float, default=0.1, minimum=0.0, doc="low-pass of the path-angle rate, s"),
        "bottom_pullout_g": Field(float, default=0.0, minimum=0.0,
                                  doc="the dive's planned vertical deceleration onto the loop's bottom, g "
                                      "(0: the sinusoid all the way down)"),
        "bottom_window": Field(float, default=0.0, minimum=0.0, maximum=math.pi,
                               doc="loop phase before the lowest point flown on that profile, rad"),
        "bottom_max_m": Field(float, default=0.0, minimum=0.0,
                              doc="the profile's bottom is never above this height, m (0: no ceiling)"),
        "bottom_lift_share": Field(float, default=0.0, minimum=0.0, maximum=1.0,
                                   doc="> 0: the profile brakes at this share of the lift above 1 g the wing gives at "
                                       "the present airspeed (within 0.1-1 g) instead of bottom_pullout_g; needs lift"),
        "bottom_inversion_mix": Field(float, default=0.0, minimum=0.0, maximum=1.0,
                                      doc="share of the bank that asks the lift for the profile's vertical "
                                          "acceleration, blended in the profile's window (0: none); needs lift"),
        "bottom_vz_gain": Field(float, default=2.0, minimum=0.0,
                                doc="that acceleration's gain on the vertical-speed error, 1/s"),
        "lift": {
            "one_g_airspeed": Field(float, default=0.0, minimum=0.0,
                                    doc="the airspeed at which the vehicle's held CL carries its weight, wings "
                                        "level, m/s (the albatross at CL 1.5: 11.81; 0: no lift model)"),
            "CL": Field(float, default=1.5, minimum=0.05, maximum=3.0, doc="the lift coefficient the vehicle holds"),
            "schedule": PITCH_SCHEMA["schedule"],  # the vehicle's CL schedule, as the pitch setpoint knows it
        },
    },
    "law": {
        "kz": Field(float, doc="bank per metre above zc, rad/m"),
        "zc": Field(float, doc="switching height, m (the shear locator moves it)"),
        "kg": Field(float, doc="bank per rad of path angle"),
        "kp": Field(float, doc="bank per rad of heading error"),
        "psi_t": Field(float, doc="mean heading against the wind, rad (pi/2 into it, pi across it)"),
        "bank_max": Field(float, minimum=0.0, maximum=math.pi / 2, doc="bank saturation, rad"),
        "kv": Field(float, default=0.0, doc="bank per m/s of airspeed above V_ref"),
        "V_ref": Field(float, default=0.0, minimum=0.0, doc="reference airspeed of the kv term, m/s"),
        "kh": Field(float, default=0.0, doc="bank per m/s of climb rate"),
    },
    "shear": {
        "enabled": Field(bool, default=True, doc="locate the shear layer from measured wind and height"),
        "offset_m": Field(float, default=3.0, doc="zc = located shear height + this"),
        "zc_time_constant_s": Field(float, default=0.5, minimum=1e-3, doc="zc follows the estimate with this lag"),
        "zc_min": Field(float, default=3.0, doc="zc never below this, m"),
        "zc_max": Field(float, default=20.0, doc="zc never above this, m"),
        "bin_m": Field(float, default=0.25, minimum=0.01, doc="height bin of the wind map, m"),
        "min_samples": Field(int, default=3, minimum=1, doc="samples a bin needs to count"),
        "peak_margin_m": Field(float, default=0.5, minimum=0.0,
                               doc="the gradient must fall to half this far below and above the peak, m"),
        "min_gradient": Field(float, default=0.2, minimum=0.0, doc="least dW/dz that counts as a shear, 1/s"),
        "update_s": Field(float, default=0.5, minimum=0.0, doc="period of the peak search, s"),
        "memory_samples": Field(int, default=200, minimum=1, doc="running-mean memory per bin, samples"),
        "smooth_bins": Field(int, default=1, minimum=1, doc="half-width of the gradient stencil, bins"),
        "surface_shear": Field(bool, default=False,
                               doc="a gradient steepest at the lowest height flown counts as a shear there"),
        "surface_max_m": Field(float, default=3.0, minimum=0.0,
                               doc="... when that lowest height is at most this above the sea, m"),
    },
    "wind": {
        "source": Field(str, default="message", choices=("message", "triangle"),
                        doc="the WIND message (an estimator's, lagging) or each frame's wind triangle "
                            "(ground velocity - airspeed along the heading)"),
        "direction_tau_s": Field(float, default=0.0, minimum=0.0,
                                 doc="the heading reference is the wind vector low-passed with this, s"),
    },
    "adaptation": {
        "enabled": Field(bool, default=True, doc="run the cycle-rate extremum seeker"),
        "parameters": Field(list, default=["zc"], check=_adaptable_list,
                            doc="what it adapts: zc (a correction to it), psi_t, bank_max, kz, kg, kp"),
        "amplitude": Field(list, default=[0.5], check=_numbers, doc="dither amplitude per parameter"),
        "gain": Field(list, default=[0.3], check=_numbers, doc="integrator gain per parameter, per m of J"),
        "lower": Field(list, default=[-3.0], check=_numbers, doc="lower bound per parameter"),
        "upper": Field(list, default=[6.0], check=_numbers, doc="upper bound per parameter"),
        "max_step": Field(list, default=[0.5], check=_numbers, doc="largest change per cycle per parameter"),
        "period_cycles": Field(int, default=4, minimum=2, doc="dither period, cycles"),
        "washout": Field(float, default=0.2, minimum=1e-3, maximum=1.0, doc="weight of the newest J in its running mean"),
        "warmup_cycles": Field(int, default=1, minimum=0, doc="cycles flown before the first update"),
        "safe_airspeed": Field(float, default=8.0, minimum=0.0, doc="J's airspeed margin reference, m/s"),
        "airspeed_weight": Field(float, default=1.0, minimum=0.0, doc="J penalty, m per m/s below safe_airspeed"),
        "energy_weight": Field(float, default=1.0, minimum=0.0, doc="J penalty, m per m of energy lost in a cycle"),
    },
    "cycles": {
        "hysteresis_m": Field(float, default=1.5, minimum=0.01, doc="a minimum counts after this rise, m"),
        "max_period_s": Field(float, default=20.0, minimum=0.1, doc="a cycle closes after this long at the latest"),
    },
}

CONTROLLER_SCHEMA = {
    "controller": Field(str, choices=("esc1", "esc2", "soar")),
    "objective": Field(str, default=None, choices=("j1", "j2"), doc="the ESCs' objective (esc1/esc2 only)"),
    "esc1": Field(dict, default=None),
    "esc2": Field(dict, default=None),
    "soar": Field(dict, default=None),
    "disturbance": DISTURBANCE_SCHEMA,
}


def validate_controller(data: dict[str, Any], source: str | None = None, prefix: str = "") -> dict[str, Any]:
    """Validate the controller keys of a config; the chosen controller's section is required."""
    out = validate(data, CONTROLLER_SCHEMA, prefix, source)
    chosen = out["controller"]
    for name, schema in (("esc1", ESC1_SCHEMA), ("esc2", ESC2_SCHEMA), ("soar", SOAR_SCHEMA)):
        if out[name] is not None or name == chosen:
            if out[name] is None:
                raise ConfigError(f"{prefix}{name}", f"missing: controller is {chosen}", source)
            out[name] = validate(out[name], schema, f"{prefix}{name}.", source)
    if chosen in ("esc1", "esc2") and out["objective"] is None:
        raise ConfigError(f"{prefix}objective", f"missing required key (controller {chosen})", source)
    if out["soar"] is not None:
        if out["soar"]["form"] == "loiter":
            missing = [k for k, v in out["soar"]["loiter"].items() if v is None]
            if missing:
                raise ConfigError(f"{prefix}soar.loiter.{missing[0]}", "missing: soar.form is loiter", source)
            lo = out["soar"]["loiter"]
            if lo["bank_min"] > lo["bank_max"]:
                raise ConfigError(f"{prefix}soar.loiter.bank_min", f"{lo['bank_min']} is above bank_max "
                                  f"{lo['bank_max']}", source)
            for key in ("bottom_lift_share", "bottom_inversion_mix"):
                if lo[key] > 0.0 and lo["lift"]["one_g_airspeed"] == 0.0:
                    raise ConfigError(f"{prefix}soar.loiter.lift.one_g_airspeed",
                                      f"missing: soar.loiter.{key} needs the vehicle's lift model", source)
            if out["soar"]["adaptation"]["enabled"] and out["soar"]["adaptation"]["parameters"] not in ([], ["zc"]):
                raise ConfigError(f"{prefix}soar.adaptation.parameters",
                                  "the loiter law adapts zc only (its mid height)", source)
        ad = out["soar"]["adaptation"]
        n = len(ad["parameters"])
        for key in ("amplitude", "gain", "lower", "upper", "max_step"):
            if len(ad[key]) != n:
                raise ConfigError(f"{prefix}soar.adaptation.{key}",
                                  f"needs {n} values, one per parameter {ad['parameters']}, got {len(ad[key])}", source)
    return out


def build_esc(config: dict[str, Any], dt: float, runs: int = 1) -> ClassicESC | AugmentedESC:
    """The ESC a validated controller config describes, discretised at step dt (s).

    ``runs`` > 1 gives that many identical, independent loops stepped together.
    """
    if config["controller"] == "esc1":
        p = config["esc1"]
        phi_hat0 = np.full(runs, p["phi_hat0"]) if runs > 1 else p["phi_hat0"]
        return ClassicESC(a=p["a"], omega=p["omega"], b=p["b"], phase=p["phase"], k=p["k"],
                          h=p["h"], dt=dt, lowpass=p["lowpass"], phi_hat0=phi_hat0)
    p = config["esc2"]
    phi_hat0 = np.full(runs, p["phi_hat0"]) if runs > 1 else p["phi_hat0"]
    return AugmentedESC.paper(a=p["a"], omega=p["omega"], b=p["b"], phase=p["phase"], k2=p["k2"],
                              c1=p["c1"], c2=p["c2"], c3=p["c3"], c4=p["c4"], c5=p["c5"],
                              c6=p["c6"], dt=dt, phi_hat0=phi_hat0)


def build_soaring(section: dict[str, Any]) -> SoaringController:
    """The soaring controller a validated ``soar`` section describes."""
    law = BankLawParams(**section["law"])
    sh = section["shear"]
    shear = None
    if sh["enabled"]:
        shear = ShearSettings(offset_m=sh["offset_m"], zc_time_constant_s=sh["zc_time_constant_s"],
                              zc_min=sh["zc_min"], zc_max=sh["zc_max"],
                              locator={k: sh[k] for k in ("bin_m", "min_samples", "min_gradient", "update_s",
                                                          "memory_samples", "smooth_bins", "surface_shear", "peak_margin_m",
                                                          "surface_max_m")})
    ad = section["adaptation"]
    adaptation = None
    if ad["enabled"] and ad["parameters"]:
        settings = CycleEscSettings(*(tuple(float(v) for v in ad[k]) for k in
                                      ("amplitude", "gain", "lower", "upper", "max_step")),
                                    period_cycles=ad["period_cycles"], washout=ad["washout"])
        adaptation = AdaptationSettings(tuple(ad["parameters"]), settings,
                                        MarginObjective(ad["safe_airspeed"], ad["airspeed_weight"], ad["energy_weight"]),
                                        ad["warmup_cycles"])
    cyc = section["cycles"]
    loiter = None
    if section["form"] == "loiter":
        lift = section["loiter"]["lift"]
        model = LiftModel(lift["one_g_airspeed"], lift["CL"], schedule_from_config(lift["schedule"])) \
            if lift["one_g_airspeed"] > 0 else None
        loiter = LoiterLawParams(**dict(section["loiter"], lift=model))
    return SoaringController(law, shear, adaptation, cyc["hysteresis_m"], cyc["max_period_s"],
                             WindSettings(section["wind"]["source"], section["wind"]["direction_tau_s"]), loiter)


class ObjectiveESC:
    """ESC1/ESC2 behind the controller interface: measure J from the sample, then step the ESC.

    Owns the objective, the Wdot estimate J1 needs (from the measured wind) and the
    optional measurement disturbance, so the companion has one path for every controller.
    """

    def __init__(self, config: dict[str, Any], dt: float, wind_rate_tau_s: float = 0.05) -> None:
        self.esc = build_esc(config, dt)
        self.objective = OBJECTIVES[config["objective"]]
        self.needs_wind_rate = config["objective"] == "j1"
        self.wind_rate = WindRateEstimator(dt, wind_rate_tau_s)
        self.disturbance = build_disturbance(config)
        self.last_J = math.nan
        self.dither = 0.0

    def step(self, t: float, sample: Any) -> float:
        if self.needs_wind_rate:
            # J1 in the wind's own frame: Wdot of the wind's speed, psi the heading against the wind
            # (pi/2 into it), so a wind from any direction is measured as the paper's from the North;
            # for the paper's wind (from 0 deg) this is exactly its formula.
            wind_from = sample.wind_from if math.isfinite(sample.wind_from) else 0.0
            speed = sample.wind_speed if math.isfinite(sample.wind_speed) else sample.wind
            sample = dataclasses.replace(sample, wind_rate=self.wind_rate.step(speed),
                                         psi=heading_to_wind(sample.psi, wind_from))
        J = float(self.objective(sample))
        self.last_J = J
        if self.disturbance is not None:
            J = self.disturbance(J)
        bank = float(self.esc.step(t, J))
        self.dither = float(self.esc.components["dither"][0])
        return bank

    def hold(self, phi_hat: Any) -> None:
        self.esc.hold(phi_hat)

    def reset(self) -> None:
        """A gap in the telemetry: Wdot restarts settled (the ESC keeps its estimate)."""
        self.wind_rate.reset()

    @property
    def components(self) -> dict[str, float]:
        return {"J": self.last_J, "phi_hat": float(self.esc.phi_hat[0])}


def needs_wind(config: dict[str, Any]) -> bool:
    """Whether the controller needs the WIND message (J1's Wdot, the soaring law's heading,
    unless the soaring controller takes its wind from the wind triangle)."""
    if config["controller"] == "soar":
        return config["soar"]["wind"]["source"] == "message"
    return config["objective"] == "j1"


def build_controller(config: dict[str, Any], dt: float, wind_rate_tau_s: float = 0.05) -> ObjectiveESC | SoaringController:
    """The controller a validated config describes, stepped every ``dt`` seconds."""
    if config["controller"] == "soar":
        return build_soaring(config["soar"])
    return ObjectiveESC(config, dt, wind_rate_tau_s)


def build_disturbance(config: dict[str, Any]) -> UniformDisturbance | None:
    d = config["disturbance"]
    return UniformDisturbance(d["fraction"], d["seed"]) if d["fraction"] > 0 else None


PRESET_FOLDER = Path(__file__).with_name("presets")


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_FOLDER.glob("*.yaml"))


def load_preset(name: str, _seen: tuple[str, ...] = ()) -> dict[str, Any]:
    """The raw mapping of a shipped preset such as ``case1-esc2``.

    A preset may start from another (``preset: soar``) and override its keys.
    """
    if name not in preset_names():
        raise ConfigError("preset", f"unknown preset {name!r}; shipped: {', '.join(preset_names())}")
    if name in _seen:
        raise ConfigError("preset", f"presets refer to each other in a loop: {' -> '.join(_seen + (name,))}")
    data = dict(load_yaml(PRESET_FOLDER / f"{name}.yaml") or {})
    base = data.pop("preset", None)
    return merge(load_preset(base, _seen + (name,)), data) if base else data
