"""One telemetry snapshot in SI units and the paper's frame: what the ESC's objective sees.

Built at the MAVLink edge (``companion.link``) or directly by the offline simulation;
everything downstream of it is free of MAVLink units and NED conventions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Telemetry:
    """A sample at vehicle time ``t`` (s).

    ``V`` airspeed (m/s), ``z`` height above the sea (m), ``gamma`` air-relative flight
    path angle (rad, nose up positive), ``psi`` heading from East, counter-clockwise
    (rad), ``phi`` bank (rad, right wing down positive), ``wind_rate`` the rate of change
    of the wind speed felt along the flight, Wdot (m/s^2), when it is known.
    """

    t: float
    V: float
    z: float
    gamma: float
    psi: float
    phi: float = 0.0
    wind_rate: float = math.nan

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.t, self.V, self.z, self.gamma, self.psi, self.phi))


def heading_from_yaw(yaw_rad: float) -> float:
    """The paper's psi (from East, counter-clockwise) from a NED yaw (from North, clockwise)."""
    return math.pi / 2.0 - yaw_rad


def flight_path_angle(climb_rate: float, airspeed: float) -> float:
    """Air-relative gamma from the climb rate (m/s, up positive) and airspeed (m/s)."""
    if not airspeed > 0:
        return math.nan
    return math.asin(max(-1.0, min(1.0, climb_rate / airspeed)))
