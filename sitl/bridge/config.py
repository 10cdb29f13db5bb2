"""The bridge's YAML configuration: ``default.yaml`` merged with the user's file, validated.

``default.yaml`` holds every default (one source of truth); the schema here only says
what each key may be, so a bad value ends the CLI with exit 2 naming its dotted key.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from companion.schema import ConfigError, Field, load_yaml, merge, validate
from sitl.air import JSBSIM_MODELS, MAX_TURBULENCE_SEED
from sitl.aircraft import NAMES as AIRCRAFT_NAMES
from sitl.bridge.sensors import PRESETS as SENSOR_PRESETS
from sitl.gusts import SHAPES as GUST_SHAPES
from sitl.wind import SCHEDULED

DEFAULT_PATH = Path(__file__).with_name("default.yaml")

MODE_NAMES = ("MANUAL", "STABILIZE", "FBWA", "GUIDED")
STREAM_GROUPS = ("EXT_STAT", "POSITION", "EXTRA1", "EXTRA2", "EXTRA3")


def _num(minimum: float | None = None, maximum: float | None = None, doc: str = "") -> Field:
    return Field(float, minimum=minimum, maximum=maximum, doc=doc)


def _positive(doc: str = "") -> Field:
    return Field(float, check=lambda v: None if v > 0 else f"must be > 0, got {v!r}", doc=doc)


INTENSITY_NAMES = ("none", "light", "moderate", "severe", "marine")


def _intensity(value: Any) -> str | None:
    if isinstance(value, str):
        return None if value in INTENSITY_NAMES else f"must be one of {list(INTENSITY_NAMES)} or W20 in m/s, got {value!r}"
    return None if value >= 0 else f"W20 must be >= 0 m/s, got {value!r}"


def _maybe(minimum: float | None = None, maximum: float | None = None) -> Field:
    """A sensor value: null takes the preset's."""
    return Field(float, default=None, minimum=minimum, maximum=maximum)


#: Continuous turbulence (sitl/turbulence.py, sitl/air.py).
TURBULENCE_SCHEMA = {
    "intensity": Field((str, float), check=_intensity,
                       doc="none, light, moderate, severe, W20 (m/s), or marine (scaled to the mean wind over the sea)"),
    "seed": Field(int, minimum=0, maximum=MAX_TURBULENCE_SEED, doc="each seed its own realisation, in both plants"),
    "reference_height_m": _positive("point mass: the height its forming filters are made for"),
    "reference_airspeed_mps": _positive("point mass: the airspeed its forming filters are made for"),
    "jsbsim_model": Field(str, choices=tuple(JSBSIM_MODELS)),
    "friction_velocity_mps": Field(float, default=None, minimum=0.0, maximum=5.0,
                                   doc="marine only: u* (m/s) given; null: from the mean wind "
                                       "(sitl/marine_turbulence.py)"),
}
#: One 1-cosine gust (sitl/gusts.py), an item of the ``gusts`` list.
GUST_SCHEMA = {
    "amplitude_mps": _num(-100.0, 100.0),
    "length_m": _positive("d_m, the distance to the full amplitude"),
    "shape": Field(str, default="pulse", choices=GUST_SHAPES),
    "from_deg": Field(float, default=0.0, minimum=-360.0, maximum=360.0),
    "up_deg": Field(float, default=0.0, minimum=-90.0, maximum=90.0),
    "at_time_s": Field(float, default=None, minimum=0.0),
    "at_x_m": Field(float, default=None),
    "at_y_m": Field(float, default=None),
    "radius_m": Field(float, default=10.0, check=lambda v: None if v > 0 else f"must be > 0, got {v!r}"),
}
#: One change of the mean wind, an item of ``wind_schedule.events``.
EVENT_SCHEMA = {
    "at_s": _num(0.0),
    "over_s": Field(float, default=0.0, minimum=0.0),
    "W0": Field(float, default=None, minimum=0.0),
    "V_ref": Field(float, default=None, minimum=0.0),
    "zm": Field(float, default=None),
    "from_deg": Field(float, default=None, minimum=-3600.0, maximum=3600.0),
}
WIND_SCHEDULE_SCHEMA = {
    "from_deg": _num(-360.0, 360.0),
    "events": Field(list),
}
#: Sensor errors at the MAVLink edge (sitl/bridge/sensors.py); null: the preset's value.
SENSORS_SCHEMA = {
    "preset": Field(str, choices=SENSOR_PRESETS),
    "seed": Field(int, minimum=0, maximum=2**31 - 1),
    "airspeed": {"noise_pa": _maybe(0.0), "bias_pa": _maybe(-1000.0, 1000.0)},
    "altitude": {"noise_m": _maybe(0.0), "bias_m": _maybe(-100.0, 100.0)},
    "attitude": {"noise_deg": _maybe(0.0, 30.0), "bias_deg": _maybe(-30.0, 30.0),
                 "yaw_noise_deg": _maybe(0.0, 90.0), "yaw_bias_deg": _maybe(-180.0, 180.0)},
    "latency": {"attitude_s": _maybe(0.0, 2.0), "position_s": _maybe(0.0, 2.0)},
    "wind": {"lag_s": _maybe(0.0, 600.0), "noise_mps": _maybe(0.0, 50.0)},
}
#: One control surface driven by an ArduPlane servo channel (JSON physics mode).
SURFACE_SCHEMA = {
    "channel": Field(int, minimum=1, maximum=32, doc="ArduPlane's SERVOn output, 1-based"),
    "max_deg": _num(0.0, 90.0, "deflection at PWM 1000/2000 (deg)"),
    "reversed": Field(bool),
}
JSON_SCHEMA = {
    "port": Field(int, minimum=1, maximum=65535),
    "rate_hz": Field(float, default=None, minimum=50.0, maximum=5000.0, doc="physics steps per second"),
    "tow_s": Field(float, default=None, minimum=0.0, doc="physics seconds carried before the release"),
    "idle_timeout_s": _num(0.1, 3600.0),
    "surfaces": {name: SURFACE_SCHEMA for name in ("aileron", "elevator", "rudder")},
    # ArduPilot's SITL adds its SIM_ACC*_RND / SIM_GYR*_RND noise only with the throttle above
    # SIM_INS_THR_MIN (and the gyro's scaled by the throttle): nothing on a glider. The IMU's
    # white noise of a glider therefore comes with the answers (docs/arduplane.md, sensors).
    "imu_noise": {
        "accel_mps2": Field(float, default=0.0, minimum=0.0, maximum=50.0,
                            doc="standard deviation of the accelerometer's white noise per answer (m/s^2)"),
        "gyro_dps": Field(float, default=0.0, minimum=0.0, maximum=100.0,
                          doc="standard deviation of the gyro's white noise per answer (deg/s)"),
        "seed": Field(int, default=1, minimum=0, doc="the noise's random seed"),
    },
}
#: The sections that describe the air and the sensors, as a scenario may give them at its top.
WORLD_SECTIONS = ("turbulence", "gusts", "wind_schedule", "sensors")

SCHEMA = {
    "vehicle": {
        "sysid": Field(int, minimum=1, maximum=255),
        "compid": Field(int, minimum=1, maximum=255),
        "initial_mode": Field(str, choices=MODE_NAMES),
    },
    "home": {
        "lat_deg": _num(-89.0, 89.0),
        "lon_deg": _num(-180.0, 180.0),
    },
    "initial": {
        "x": _num(), "y": _num(),
        "z": _positive("m above the sea"),
        "V": _positive("m/s"),
        "gamma": _num(-1.5, 1.5), "psi": _num(),
    },
    "wind": {
        "logistic": {"W0": _num(0.0), "delta": _positive(), "zm": _num()},
        "log": {"V_ref": _num(0.0), "z_ref": _positive(), "z0": _positive(), "z_floor": _positive()},
    },
    "plant": {
        "aircraft": Field(str, choices=AIRCRAFT_NAMES, doc="the aircraft both plants fly (sitl/aircraft.py)"),
        "CL": Field(float, default=None, minimum=0.1, maximum=3.0, doc="null: the aircraft's held CL"),
        "CL_schedule": {"enabled": Field(bool), "slope": _maybe(0.0, 10.0), "above_mps": _maybe(0.0, 100.0),
                        "CL_min": _maybe(0.05, 3.0)},
        "point_mass": {"physics_rate_hz": _num(1.0, 100000.0), "bank_time_constant_s": _num(0.0, 10.0)},
        "jsbsim": {"physics_rate_hz": _num(1.0, 100000.0)},
    },
    "telemetry": {
        "tick_rate_hz": _num(1.0, 1000.0),
        "heartbeat_rate_hz": _num(0.1, 50.0),
        "stream_rates_hz": {name: Field(int, minimum=0, maximum=1000) for name in STREAM_GROUPS},
    },
    "lockstep": {"timeout_s": _num(0.001, 60.0), "resend_before_heartbeat_s": _num(0.0, 60.0),
                 "spin_s": _num(0.0, 0.1), "latency_s": _num(0.0, 60.0)},
    "realtime": {"wait_for_heartbeat": Field(bool)},
    "reboot": {
        "at_s": Field(list, check=lambda v: None if all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                        and x > 0 for x in v)
                      else f"expected a list of plant times > 0 (s), got {v!r}"),
        "silent_s": _num(0.0, 600.0),
        "mode": Field(str, default=None, choices=MODE_NAMES),
    },
    "report_interval_s": _num(0.1, 3600.0),
    "params": {
        "ROLL_LIMIT_DEG": _num(0.0, 90.0),
        "GUIDED_TIMEOUT": _num(0.0, 60.0),
    },
    "setpoint": {"quaternion_norm_tolerance": _num(0.0, 0.5)},
    "turbulence": TURBULENCE_SCHEMA,
    "gusts": Field(list),
    "wind_schedule": WIND_SCHEDULE_SCHEMA,
    "sensors": SENSORS_SCHEMA,
    "json": JSON_SCHEMA,
}


def check_world(config: dict[str, Any], wind_name: str | None = None) -> dict[str, Any]:
    """Validate the list items of ``gusts`` and ``wind_schedule.events`` (defaults filled in,
    keys named ``gusts.0.length_m``...), that a friction velocity comes with intensity
    marine only, and, given the profile's name, that the schedule
    changes what that profile has (W0 for logistic, V_ref for log, zm for logistic only)."""
    from sitl.gusts import CosineGust
    from sitl.wind import MeanWind, WindChange, make_wind

    gusts = []
    for i, item in enumerate(config["gusts"]):
        gust = validate(item, GUST_SCHEMA, f"gusts.{i}.")
        try:
            CosineGust(**gust)
        except ValueError as err:
            raise ConfigError(f"gusts.{i}", str(err)) from None
        gusts.append(gust)
    events = []
    for i, item in enumerate(config["wind_schedule"]["events"]):
        event = validate(item, EVENT_SCHEMA, f"wind_schedule.events.{i}.")
        if all(event[q] is None for q in SCHEDULED):
            raise ConfigError(f"wind_schedule.events.{i}", f"an event changes at least one of {list(SCHEDULED)}")
        events.append(event)
    out = dict(config, gusts=gusts, wind_schedule=dict(config["wind_schedule"], events=events))
    turbulence = config["turbulence"]
    if turbulence.get("friction_velocity_mps") is not None and turbulence["intensity"] != "marine":
        raise ConfigError("turbulence.friction_velocity_mps",
                          f"scales intensity marine only, not intensity {turbulence['intensity']!r}")
    if wind_name is not None:
        changes = tuple(WindChange(e["at_s"], q, e[q], e["over_s"])
                        for e in events for q in SCHEDULED if e[q] is not None)
        try:
            MeanWind(make_wind(wind_name, **config["wind"].get(wind_name, {})),
                     out["wind_schedule"]["from_deg"], changes)
        except ValueError as err:
            raise ConfigError("wind_schedule.events", str(err)) from None
    return out


def steps_per_tick(config: dict[str, Any], plant_name: str) -> int:
    """Physics steps per telemetry tick; the plant's rate must be a whole multiple of the tick rate."""
    section = "jsbsim" if plant_name == "jsbsim" else "point_mass"
    rate = config["plant"][section]["physics_rate_hz"]
    tick = config["telemetry"]["tick_rate_hz"]
    ratio = rate / tick
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError(f"plant.{section}.physics_rate_hz",
                          f"must be a whole multiple (>= 1) of telemetry.tick_rate_hz ({tick:g}), got {rate:g}")
    return int(round(ratio))


def _check_wind(config: dict[str, Any]) -> None:
    log = config["wind"]["log"]
    if not log["z_ref"] > log["z0"]:
        raise ConfigError("wind.log.z_ref", f"must exceed wind.log.z0 ({log['z0']}), got {log['z_ref']}")
    if not log["z_floor"] > log["z0"]:
        raise ConfigError("wind.log.z_floor", f"must exceed wind.log.z0 ({log['z0']}), got {log['z_floor']}")
    if not math.isfinite(1.0 / config["telemetry"]["tick_rate_hz"]):
        raise ConfigError("telemetry.tick_rate_hz", "must be finite")


def load_config(path: str | Path | None = None, plant_name: str = "point-mass",
                wind_name: str | None = None) -> dict[str, Any]:
    """The validated config: defaults, overridden by ``path`` if given (``wind_name``: the
    profile flown, to check the wind schedule against it)."""
    data = load_yaml(DEFAULT_PATH)
    source = str(DEFAULT_PATH)
    if path is not None:
        user = load_yaml(path)
        source = str(path)
        if user is None:
            user = {}
        if not isinstance(user, dict):
            raise ConfigError("<top>", f"expected a mapping, got {type(user).__name__}", source)
        data = merge(data, user)
    try:
        config = validate(data, SCHEMA, source=source)
        _check_wind(config)
        config = check_world(config, wind_name)
        steps_per_tick(config, plant_name)
    except ConfigError as err:
        if err.source is None:
            raise ConfigError(err.key, str(err).split(": ", 1)[1], source) from None
        raise
    return config
