"""The controller keys of a config, the shipped presets, and ``build_controller``.

One place turns a validated config into a controller (``companion.controller.Controller``)
for the companion that flies over MAVLink and for the offline runs alike: ESC1/ESC2 on
their objective (``companion.objective_esc``) or the soaring controller
(``companion.soaring``). A preset (``companion/presets/NAME.yaml``) is a config that may
start from another (``preset: soar``) and says in its ``description`` what it is for; the
companion flies ``DEFAULT_PRESET`` when it is given no controller at all.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from companion.controller import Controller
from companion.objective_esc import (DISTURBANCE_SCHEMA, ESC1_SCHEMA, ESC2_SCHEMA, ObjectiveESC, build_disturbance,
                                     build_esc)
from companion.schema import ConfigError, Field, load_yaml, merge, validate
from companion.airframe import AIRFRAME_SCHEMA
from companion.cycle_soaring import build_cycle, validate_cycle
from companion.soaring import build_soaring, validate_soaring

#: What ``soar-companion`` flies without a preset or a controller: the product's soaring
#: controller for the albatross.
DEFAULT_PRESET = "cycle"

CONTROLLER_SCHEMA = {
    "controller": Field(str, choices=("esc1", "esc2", "soar", "cycle")),
    "objective": Field(str, default=None, choices=("j1", "j2"), doc="the ESCs' objective (esc1/esc2 only)"),
    "esc1": Field(dict, default=None),
    "esc2": Field(dict, default=None),
    "soar": Field(dict, default=None),
    "cycle": Field(dict, default=None, doc="the model-based soaring controller (companion/cycle_soaring.py)"),
    "airframe": AIRFRAME_SCHEMA,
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
    if out["soar"] is not None or chosen == "soar":
        if out["soar"] is None:
            raise ConfigError(f"{prefix}soar", "missing: controller is soar", source)
        out["soar"] = validate_soaring(out["soar"], f"{prefix}soar.", source)
    if out["cycle"] is not None or chosen == "cycle":
        out["cycle"] = validate_cycle(out["cycle"], f"{prefix}cycle.", source)
    if chosen in ("esc1", "esc2") and out["objective"] is None:
        raise ConfigError(f"{prefix}objective", f"missing required key (controller {chosen})", source)
    return out


def needs_wind(config: dict[str, Any]) -> bool:
    """Whether the controller needs the WIND message (J1's Wdot, the soaring law's heading,
    unless the soaring controller takes its wind from the wind triangle)."""
    if config["controller"] in ("soar", "cycle"):
        return config[config["controller"]]["wind"]["source"] == "message"
    return config["objective"] == "j1"


def build_controller(config: dict[str, Any], dt: float, wind_rate_tau_s: float = 0.05) -> Controller:
    """The controller a validated config describes, stepped every ``dt`` seconds."""
    if config["controller"] == "soar":
        return build_soaring(config["soar"])
    if config["controller"] == "cycle":
        return build_cycle(config)
    return ObjectiveESC.from_config(config, dt, wind_rate_tau_s)


# -- presets ----------------------------------------------------------------------------------

PRESET_FOLDER = Path(__file__).with_name("presets")


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_FOLDER.glob("*.yaml"))


def _preset_file(name: str, seen: tuple[str, ...]) -> dict[str, Any]:
    if name not in preset_names():
        raise ConfigError("preset", f"unknown preset {name!r}; shipped: {', '.join(preset_names())}")
    if name in seen:
        raise ConfigError("preset", f"presets refer to each other in a loop: {' -> '.join(seen + (name,))}")
    data = load_yaml(PRESET_FOLDER / f"{name}.yaml") or {}
    if not isinstance(data, dict):
        raise ConfigError("<top>", "a preset is a mapping", str(PRESET_FOLDER / f"{name}.yaml"))
    return data


def load_preset(name: str, _seen: tuple[str, ...] = ()) -> dict[str, Any]:
    """The raw config of a shipped preset such as ``case1-esc2``, its ``preset:`` base merged under it."""
    data = dict(_preset_file(name, _seen))
    data.pop("description", None)
    base = data.pop("preset", None)
    return merge(load_preset(base, _seen + (name,)), data) if base else data


def preset_description(name: str) -> str:
    """What a preset is for, in one line (its ``description``)."""
    return str(_preset_file(name, ()).get("description", "")).strip()


__all__ = ["CONTROLLER_SCHEMA", "DEFAULT_PRESET", "ESC1_SCHEMA", "ESC2_SCHEMA", "build_controller",
           "build_disturbance", "build_esc", "load_preset", "needs_wind", "preset_description", "preset_names",
           "validate_controller"]
