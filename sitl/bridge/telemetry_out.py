"""VehicleState -> MAVLink messages: the one place with unit and frame conversions.

Inside: SI units, the paper's ENU frame (x East, y North, z up above the sea, psi from
East counter-clockwise) and the plant's NED attitude. Out: MAVLink's NED frame, yaw from
North clockwise, lat/lon in 1e-7 deg around the configured home (at sea level, paper
origin x = y = 0), mm, cm/s, centi-degrees, WIND.direction where the wind comes FROM.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.plants.base import VehicleState

if TYPE_CHECKING:
    from sitl.bridge.vehicle import Vehicle

# ArduPilot's LOCATION_SCALING_FACTOR: metres per 1e-7 degree of latitude.
METRES_PER_E7_DEG = 0.011131884502145034

SENSORS = (mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
           | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE | mavlink.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
           | mavlink.MAV_SYS_STATUS_SENSOR_GPS | mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
           | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION | mavlink.MAV_SYS_STATUS_AHRS)
CAPABILITIES = (mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | mavlink.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT)
FLIGHT_SW_VERSION = (0 << 24) | (1 << 16) | (0 << 8) | mavlink.FIRMWARE_VERSION_TYPE_DEV


@dataclass
class Frame:
    """One telemetry tick: the state at ``time_boot_ms`` and the vehicle that flies it."""

    time_boot_ms: int
    state: VehicleState
    vehicle: Vehicle
    boot_unix_us: int


@functools.lru_cache(maxsize=8)
def _home_e7(home_lat_deg: float, home_lon_deg: float) -> tuple[int, int, float]:
    """Home in 1e-7 deg and the metres per 1e-7 deg of longitude there (the same for every frame)."""
    return (round(home_lat_deg * 1e7), round(home_lon_deg * 1e7),
            METRES_PER_E7_DEG * math.cos(math.radians(home_lat_deg)))


def latlon_e7(x_east: float, y_north: float, home_lat_deg: float, home_lon_deg: float) -> tuple[int, int]:
    """Flat-earth offset from home (as ArduPilot's Location::offset does), in 1e-7 deg."""
    lat0, lon0, metres_per_e7_lon = _home_e7(home_lat_deg, home_lon_deg)
    lat = lat0 + y_north / METRES_PER_E7_DEG
    lon = lon0 + x_east / metres_per_e7_lon
    return int(round(lat)), int(round(lon))


def _wrap_pi(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _clamp_int(value: float, lo: int, hi: int) -> int:
    if not math.isfinite(value):
        return 0
    rounded = round(value)
    return lo if rounded < lo else hi if rounded > hi else rounded


def wind_from_deg(wind_north: float, wind_east: float) -> float:
    """WIND.direction: where the wind comes FROM, deg in (-180, 180] as ArduPilot sends it."""
    return math.degrees(math.atan2(-wind_east, -wind_north))


def heartbeat_args(vehicle: Vehicle) -> tuple:
    base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    base |= mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
    if vehicle.mode_name != "MANUAL":
        base |= mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
    if vehicle.mode_name == "GUIDED":
        base |= mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
    status = mavlink.MAV_STATE_EMERGENCY if vehicle.ditched else mavlink.MAV_STATE_ACTIVE
    return mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, base, vehicle.mode, status, 3


def heartbeat(vehicle: Vehicle) -> Any:
    return mavlink.MAVLink_heartbeat_message(*heartbeat_args(vehicle))


# Each streamed message's constructor arguments (pymavlink's declaration order) for a frame:
# the pymavlink message objects and the bridge's direct encoder (sitl.bridge.fastpack) share them.
def _heartbeat(f: Frame) -> tuple:
    return heartbeat_args(f.vehicle)


def _attitude(f: Frame) -> tuple:
    s = f.state
    return f.time_boot_ms, s.roll, s.pitch, _wrap_pi(s.yaw), s.p, s.q, s.r


def _heading_deg(s: VehicleState) -> float:
    return math.degrees(s.yaw) % 360.0


def _vfr_hud(f: Frame) -> tuple:
    s = f.state
    return s.V, s.ground_speed, _clamp_int(_heading_deg(s), 0, 359) % 360, 0, s.z, -s.v_down


def _global_position_int(f: Frame) -> tuple:
    s = f.state
    home = f.vehicle.home
    lat, lon = latlon_e7(s.x, s.y, home["lat_deg"], home["lon_deg"])
    alt_mm = _clamp_int(s.z * 1000.0, -2**31, 2**31 - 1)  # home at sea level: MSL = relative
    return (f.time_boot_ms, lat, lon, alt_mm, alt_mm,
            _clamp_int(s.v_north * 100.0, -32768, 32767), _clamp_int(s.v_east * 100.0, -32768, 32767),
            _clamp_int(s.v_down * 100.0, -32768, 32767), _clamp_int(_heading_deg(s) * 100.0, 0, 35999) % 36000)


def _local_position_ned(f: Frame) -> tuple:
    s = f.state
    return f.time_boot_ms, s.y, s.x, -s.z, s.v_north, s.v_east, s.v_down


def _wind(f: Frame) -> tuple:
    s = f.state
    return wind_from_deg(s.wind_north, s.wind_east), math.hypot(s.wind_north, s.wind_east), 0.0


def _nav_controller_output(f: Frame) -> tuple:
    s = f.state
    heading = _clamp_int(_heading_deg(s), 0, 359) % 360
    return math.degrees(f.vehicle.nav_roll_rad), math.degrees(s.pitch), heading, heading, 0, 0.0, 0.0, 0.0


def _sys_status(f: Frame) -> tuple:
    dropped = f.vehicle.dropped
    u16 = lambda n: min(int(n), 65535)  # noqa: E731
    return (SENSORS, SENSORS, SENSORS, 0, 65535, -1, -1, 0,
            u16(f.vehicle.dropped_total), u16(dropped["bad_data"]), u16(dropped["wrong_target"]),
            u16(dropped["bad_quaternion"]), u16(dropped["unsigned"]))


def _system_time(f: Frame) -> tuple:
    return f.boot_unix_us + f.time_boot_ms * 1000, f.time_boot_ms


# name -> (pymavlink message class, its constructor arguments for a frame)
STREAMED_ARGS = {
    "HEARTBEAT": (mavlink.MAVLink_heartbeat_message, _heartbeat),
    "SYS_STATUS": (mavlink.MAVLink_sys_status_message, _sys_status),
    "SYSTEM_TIME": (mavlink.MAVLink_system_time_message, _system_time),
    "GLOBAL_POSITION_INT": (mavlink.MAVLink_global_position_int_message, _global_position_int),
    "LOCAL_POSITION_NED": (mavlink.MAVLink_local_position_ned_message, _local_position_ned),
    "VFR_HUD": (mavlink.MAVLink_vfr_hud_message, _vfr_hud),
    "WIND": (mavlink.MAVLink_wind_message, _wind),
    "NAV_CONTROLLER_OUTPUT": (mavlink.MAVLink_nav_controller_output_message, _nav_controller_output),
    "ATTITUDE": (mavlink.MAVLink_attitude_message, _attitude),
}


def _message_encoder(cls: type, args: Any) -> Any:
    return lambda f: cls(*args(f))


ENCODERS = {name: _message_encoder(cls, args) for name, (cls, args) in STREAMED_ARGS.items()}


def encode(name: str, frame: Frame) -> Any:
    return ENCODERS[name](frame)


def home_position(vehicle: Vehicle) -> Any:
    lat, lon = latlon_e7(0.0, 0.0, vehicle.home["lat_deg"], vehicle.home["lon_deg"])
    frame = vehicle.last_frame
    time_usec = frame.time_boot_ms * 1000 if frame is not None else 0
    return mavlink.MAVLink_home_position_message(lat, lon, 0, 0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0],
                                                 0.0, 0.0, 0.0, time_usec)


def autopilot_version() -> Any:
    return mavlink.MAVLink_autopilot_version_message(CAPABILITIES, FLIGHT_SW_VERSION, 0, 0, 0,
                                                     [0] * 8, [0] * 8, [0] * 8, 0, 0, 0)
