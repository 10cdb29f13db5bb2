"""The companion's YAML config: controller (from companion.controllers), telemetry, envelope, link, log.

A file may start from a shipped preset (``preset: case1-esc2``) and override any key; a
config that names neither a preset nor a controller starts from the product's default
(``companion.controllers.DEFAULT_PRESET``). ``load_config`` returns the validated dict with
every default filled in, or raises a ``ConfigError`` naming the offending key by its dotted
path (the CLI exits 2 on it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pymavlink import mavutil

from companion.pitch import SETPOINT_SCHEMA
from companion.controllers import CONTROLLER_SCHEMA, DEFAULT_PRESET, load_preset, validate_controller
from companion.schema import ConfigError, Field, load_yaml, merge, validate

PLANE_MODES = tuple(mavutil.mode_mapping_byname(mavutil.mavlink.MAV_TYPE_FIXED_WING))


def _mode_name(value: str) -> str | None:
    return None if value.upper() in PLANE_MODES else f"unknown mode {value!r}; ArduPlane modes: {', '.join(PLANE_MODES)}"


TELEMETRY_SCHEMA = {
    "rate_hz": Field(float, default=50.0, minimum=1.0, maximum=400.0,
                     doc="stream rate asked of the vehicle; the ESC steps at 1/rate_hz until the "
                                        "median frame period is measured"),
    "max_age_s": Field(float, default=0.2, minimum=0.0, doc="older cached messages make a sample stale"),
    "rate_warn_fraction": Field(float, default=0.8, minimum=0.0, maximum=1.0,
                                doc="warn when the measured rate is below this fraction of rate_hz"),
    "rate_window_s": Field(float, default=2.0, minimum=0.1, doc="vehicle-time window of the rate check"),
    "max_catch_up_steps": Field(int, default=5, minimum=1,
                                doc="a longer gap between frames re-synchronises the ESC clock"),
}

WIND_RATE_SCHEMA = {
    "tau_s": Field(float, default=0.05, minimum=1e-3, maximum=10.0,
                   doc="time constant of the differentiator s/(tau s + 1) giving Wdot"),
}

ENVELOPE_SCHEMA = {
    "bank_limit_deg": Field(float, default=60.0, minimum=0.0, maximum=180.0),
    "bank_release_s": Field(float, default=0.5, minimum=0.0,
                            doc="a bank-limit episode ends after this long inside the limit (logging only)"),
    "link_loss_s": Field(float, default=1.0, minimum=0.01,
                         doc="no valid telemetry for this long (wall clock): stop sending setpoints"),
    "link_quality": {
        "enabled": Field(bool, default=True),
        "window_s": Field(float, default=2.0, minimum=0.1, maximum=60.0,
                          doc="vehicle seconds over which the share of lost telemetry frames is measured"),
        "max_loss": Field(float, default=0.3, minimum=0.0, maximum=1.0, doc="engage above this share lost"),
        "release_loss": Field(float, default=0.15, minimum=0.0, maximum=1.0, doc="release at or below it"),
        "action": Field(str, default="warn", choices=("warn", "stop"),
                        doc="warn: log and count only; stop: no setpoints while engaged (the vehicle's "
                            "GUIDED timeout takes over, as for a link loss)"),
    },
    "handover": {
        "rate_deg_s": Field(float, default=60.0, minimum=0.0, maximum=10000.0,
                            doc="at a take-over the setpoint starts at the flown bank and moves at most this "
                                "fast; 0: off"),
        "duration_s": Field(float, default=1.0, minimum=0.0, maximum=60.0,
                            doc="the rate limit lasts at least this long (vehicle s), then until the setpoint "
                                "meets the command"),
        "at_start": Field(bool, default=True,
                          doc="slew at start-up too (else only when telemetry returns or the vehicle reboots)"),
    },
    "altitude_floor": {
        "enabled": Field(bool, default=True),
        "floor_m": Field(float, default=2.0, doc="below this height (predicted): wings level"),
        "recovery_m": Field(float, default=4.0, doc="until this height is regained"),
        "lookahead_s": Field(float, default=0.5, minimum=0.0,
                             doc="engage when the height predicted this far ahead at the current sink rate is below the floor"),
    },
    "min_airspeed": {
        "enabled": Field(bool, default=True),
        "airspeed_ms": Field(float, default=6.0, minimum=0.0, doc="below this airspeed: wings level"),
        "recovery_ms": Field(float, default=8.0, minimum=0.0, doc="until this airspeed is regained"),
    },
}

LINK_SCHEMA = {
    "connect": Field(str, default="udpin:0.0.0.0:14550", doc="pymavlink connection string"),
    "baud": Field(int, default=57600, minimum=1, doc="serial links only"),
    "source_system": Field(int, default=1, minimum=1, maximum=255),
    "source_component": Field(int, default=191, minimum=1, maximum=255),
    "heartbeat_timeout_s": Field(float, default=30.0, minimum=0.1),
    "command_timeout_s": Field(float, default=1.0, minimum=0.01, doc="wait for a COMMAND_ACK"),
    "command_attempts": Field(int, default=2, minimum=1),
    "guided_at_start": Field(bool, default=True, doc="switch the vehicle to GUIDED when connected"),
    "guided_below_m": Field(float, default=None, minimum=0.0,
                            doc="with guided_at_start: let the vehicle fly its own mode (LOITER, AUTO) until it is "
                                "at or below this height (m), then take GUIDED; the flight's duration_s counts from "
                                "then. null: take GUIDED at once"),
    "mode_at_exit": Field(str, default=None, check=_mode_name,
                          doc="mode to hand the vehicle back in when the companion stops (duration, SIGTERM, "
                              "SIGINT), e.g. LOITER, RTL, FBWA; null: leave it in GUIDED (its 3 s timeout)"),
    "signing_key_file": Field(str, default=None, doc="MAVLink 2 signing key (64 hex chars or a passphrase)"),
    "peer_timeout_s": Field(float, default=3.0, minimum=0.1,
                            doc="UDP: after the vehicle's address was silent this long, its HEARTBEAT from a new "
                                "address is followed (until then other senders are refused)"),
}

LOG_SCHEMA = {
    "tlog": Field(str, default=None, doc="write every message, both directions, to this tlog"),
    "tlog_append": Field(bool, default=False,
                         doc="append to an existing tlog (a restarted companion continues the flight's log)"),
    "status_period_s": Field(float, default=1.0, minimum=0.01, doc="vehicle seconds between status lines"),
    "summary": Field(str, default=None, doc="write the flight's summary to this JSON file at the end"),
}

COMPANION_SCHEMA = {
    "telemetry": TELEMETRY_SCHEMA,
    "wind_rate": WIND_RATE_SCHEMA,
    "envelope": ENVELOPE_SCHEMA,
    "link": LINK_SCHEMA,
    "log": LOG_SCHEMA,
    "setpoint": SETPOINT_SCHEMA,
    "duration_s": Field(float, default=None, minimum=0.0, doc="stop after this much vehicle time"),
}

#: Keys that set the envelope wide open, as the paper flies (no constraints).
WIDE_ENVELOPE = {"bank_limit_deg": 180.0, "altitude_floor": {"enabled": False},
                 "min_airspeed": {"enabled": False}}


def load_config(path: str | Path | None = None, preset: str | None = None,
                overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Preset, then file, then overrides (CLI flags), validated as one config."""
    source = str(path) if path is not None else (f"preset {preset}" if preset else "<config>")
    data: dict[str, Any] = {}
    if path is not None:
        data = load_yaml(path)
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise ConfigError("<top>", f"expected a mapping, got {type(data).__name__}", source)
        data = dict(data)
    file_preset = data.pop("preset", None)
    if file_preset is not None and not isinstance(file_preset, str):
        raise ConfigError("preset", f"expected a string, got {file_preset!r}", source)
    if preset and file_preset and preset != file_preset:
        raise ConfigError("preset", f"--preset {preset} disagrees with the file's preset {file_preset}", source)
    chosen = preset or file_preset or (None if "controller" in data else DEFAULT_PRESET)
    if chosen:
        data = merge(load_preset(chosen), data)
    if overrides:
        data = merge(data, overrides)
    return validate_config(data, source)


def validate_config(data: dict[str, Any], source: str | None = None) -> dict[str, Any]:
    known = set(CONTROLLER_SCHEMA) | set(COMPANION_SCHEMA)
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(unknown[0], f"unknown key (known keys: {', '.join(sorted(known))})", source)
    controller_part = {k: v for k, v in data.items() if k in CONTROLLER_SCHEMA}
    rest = {k: v for k, v in data.items() if k in COMPANION_SCHEMA}
    config = validate_controller(controller_part, source=source)
    config.update(validate(rest, COMPANION_SCHEMA, source=source))
    env = config["envelope"]
    if env["altitude_floor"]["recovery_m"] < env["altitude_floor"]["floor_m"]:
        raise ConfigError("envelope.altitude_floor.recovery_m", "must be >= floor_m", source)
    if env["link_quality"]["release_loss"] > env["link_quality"]["max_loss"]:
        raise ConfigError("envelope.link_quality.release_loss", "must be <= max_loss", source)
    if env["min_airspeed"]["recovery_ms"] < env["min_airspeed"]["airspeed_ms"]:
        raise ConfigError("envelope.min_airspeed.recovery_ms", "must be >= airspeed_ms", source)
    if config["link"]["mode_at_exit"]:
        config["link"]["mode_at_exit"] = config["link"]["mode_at_exit"].upper()
    return config
