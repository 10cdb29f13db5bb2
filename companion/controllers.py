"""Controller set-ups: the schema of the esc1/esc2/disturbance sections and the builder.

One place turns a validated config section into an ESC object, for the companion that
flies over MAVLink and for the offline reproduction alike. The paper's ten set-ups ship
as presets (``companion/presets/caseN-escM.yaml``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from typing import Any

from companion.esc import AugmentedESC, ClassicESC
from companion.objective import UniformDisturbance
from companion.schema import ConfigError, Field, load_yaml, validate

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

CONTROLLER_SCHEMA = {
    "controller": Field(str, choices=("esc1", "esc2")),
    "objective": Field(str, choices=("j1", "j2")),
    "esc1": Field(dict, default=None),
    "esc2": Field(dict, default=None),
    "disturbance": DISTURBANCE_SCHEMA,
}


def validate_controller(data: dict[str, Any], source: str | None = None, prefix: str = "") -> dict[str, Any]:
    """Validate the controller keys of a config; the chosen controller's section is required."""
    out = validate(data, CONTROLLER_SCHEMA, prefix, source)
    chosen = out["controller"]
    for name, schema in (("esc1", ESC1_SCHEMA), ("esc2", ESC2_SCHEMA)):
        if out[name] is not None or name == chosen:
            if out[name] is None:
                raise ConfigError(f"{prefix}{name}", f"missing: controller is {chosen}", source)
            out[name] = validate(out[name], schema, f"{prefix}{name}.", source)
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


def build_disturbance(config: dict[str, Any]) -> UniformDisturbance | None:
    d = config["disturbance"]
    return UniformDisturbance(d["fraction"], d["seed"]) if d["fraction"] > 0 else None


PRESET_FOLDER = Path(__file__).with_name("presets")


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_FOLDER.glob("*.yaml"))


def load_preset(name: str) -> dict[str, Any]:
    """The raw mapping of a shipped preset such as ``case1-esc2``."""
    if name not in preset_names():
        raise ConfigError("preset", f"unknown preset {name!r}; shipped: {', '.join(preset_names())}")
    return load_yaml(PRESET_FOLDER / f"{name}.yaml")
