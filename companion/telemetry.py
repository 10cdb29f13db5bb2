"""One telemetry snapshot in SI units and the paper's frame: what the ESC's objective sees.

Built at the MAVLink edge (``companion.link``) or directly by the offline simulation;
everything downstream of it is free of MAVLink units and NED conventions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, init=False)
class Telemetry:
    """A sample at vehicle time ``t`` (s).

    ``V`` airspeed (m/s), ``z`` height above the sea (m), ``gamma`` air-relative flight
    path angle (rad, nose up positive), ``psi`` heading from East, counter-clockwise
    (rad), ``phi`` bank in the paper's sense (rad, positive turns towards increasing psi,
    i.e. left wing down: phi = -roll of MAVLink's NED attitude), ``wind_rate`` the rate of change
    of the wind speed felt along the flight, Wdot (m/s^2), when it is known; ``wind``
    the measured wind speed W blowing from North (m/s), when measured; ``wind_speed``
    and ``wind_from`` the measured wind's strength (m/s) and the direction it comes
    FROM (rad, from North, clockwise: MAVLink's WIND.direction), when measured; ``v_north``
    and ``v_east`` the ground velocity (m/s, NED: GLOBAL_POSITION_INT vx, vy), when measured;
    ``accel_x`` and ``accel_z`` the accelerometer's specific force along the body's x (forward) and
    z (down) axes (m/s^2, about -9.81 on z in level flight: SCALED_IMU), when measured.
    """

    t: float
    V: float
    z: float
    gamma: float
    psi: float
    phi: float = 0.0
    wind_rate: float = math.nan
    wind: float = math.nan
    wind_speed: float = math.nan
    wind_from: float = math.nan
    v_north: float = math.nan
    v_east: float = math.nan
    accel_x: float = math.nan
    accel_z: float = math.nan

    def __init__(self, t: float, V: float, z: float, gamma: float, psi: float, phi: float = 0.0,
                 wind_rate: float = math.nan, wind: float = math.nan, wind_speed: float = math.nan,
                 wind_from: float = math.nan, v_north: float = math.nan, v_east: float = math.nan,
                 accel_x: float = math.nan, accel_z: float = math.nan) -> None:
        # frozen, its dict filled at once: one sample is built per frame (the generated frozen
        # __init__, a guarded setattr per field, cost more than the conversions that fill it)
        self.__dict__.update(t=t, V=V, z=z, gamma=gamma, psi=psi, phi=phi, wind_rate=wind_rate, wind=wind,
                             wind_speed=wind_speed, wind_from=wind_from, v_north=v_north, v_east=v_east,
                             accel_x=accel_x, accel_z=accel_z)

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.t, self.V, self.z, self.gamma, self.psi, self.phi))


def heading_from_yaw(yaw_rad: float) -> float:
    """The paper's psi (from East, counter-clockwise) from a NED yaw (from North, clockwise)."""
    return math.pi / 2.0 - yaw_rad


def yaw_from_heading(psi_rad: float) -> float:
    """A NED yaw (from North, clockwise) from the paper's psi (from East, counter-clockwise)."""
    return math.pi / 2.0 - psi_rad


def bank_from_roll(roll_ned_rad: float) -> float:
    """The paper's bank phi from a NED roll (right wing down positive): phi = -roll."""
    return -roll_ned_rad


def roll_from_bank(bank_rad: float) -> float:
    """The NED roll (right wing down positive) that flies the paper's bank phi."""
    return -bank_rad


def flight_path_angle(climb_rate: float, airspeed: float) -> float:
    """Air-relative gamma from the climb rate (m/s, up positive) and airspeed (m/s)."""
    if not airspeed > 0:
        return math.nan
    return math.asin(max(-1.0, min(1.0, climb_rate / airspeed)))


def roll_quaternion(roll_rad: float) -> list[float]:
    """The attitude quaternion (w, x, y, z) of a pure roll (rad), as SET_ATTITUDE_TARGET carries it."""
    return [math.cos(roll_rad / 2.0), math.sin(roll_rad / 2.0), 0.0, 0.0]


def roll_pitch_quaternion(roll_rad: float, pitch_rad: float) -> list[float]:
    """The quaternion (w, x, y, z) of NED Euler roll and pitch, yaw 0 (body 3-2-1)."""
    cr, sr = math.cos(roll_rad / 2.0), math.sin(roll_rad / 2.0)
    cp, sp = math.cos(pitch_rad / 2.0), math.sin(pitch_rad / 2.0)
    return [cr * cp, sr * cp, cr * sp, -sr * sp]


def roll_from_quaternion(w: float, x: float, y: float, z: float) -> float:
    """Euler roll (rad) of a unit quaternion (w, x, y, z), NED body 3-2-1 convention."""
    return math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))


def wrap_angle(angle_rad: float) -> float:
    """The same angle in [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi
