"""The MAVLink edge of the telemetry: MAVLink messages in, ``Telemetry`` samples out.

Every unit and frame conversion of incoming telemetry happens here and only here
(mm -> m, cm/s down -> m/s up, NED yaw -> the paper's psi, NED roll -> the paper's
bank, WIND direction/speed -> W; the outgoing setpoint's bank -> roll is in ``companion.link``).
``TelemetryAssembler`` caches the latest VFR_HUD, GLOBAL_POSITION_INT and WIND and
closes one sample on each ATTITUDE; stale, missing, out-of-order and non-finite data
never reach the ESC: they are dropped and counted by reason.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

from companion.telemetry import Telemetry, bank_from_roll, flight_path_angle, heading_from_yaw, wrap_angle

#: A vehicle clock that goes back by more than this is a reboot, not reordering (ms) ...
CLOCK_RESET_MS = 5000
#: ... or a run of frames behind the newest that keeps going for this long (ms): a reboot
#: soon after boot (reordering by the link never spans this much).
CLOCK_RESET_RUN_MS = 500
#: Frames behind the newest, increasing among themselves, that confirm a reboot: one
#: corrupted or spoofed stamp does not restart the controller.
CLOCK_RESET_FRAMES = 3

#: Values beyond these are implausible for a glider's telemetry (m/s, m, m/s, rad): the
#: message is not used and ``implausible`` is counted. Wide: they catch garbage, not flight.
MAX_AIRSPEED = 150.0
MAX_HEIGHT = 20_000.0
MAX_CLIMB_RATE = 150.0
MAX_WIND_SPEED = 150.0
MAX_ANGLE = 4.0 * math.pi  # MAVLink sends angles in [-pi, pi]; twice a turn is still tolerated
MAX_SPECIFIC_FORCE = 30.0 * 9.80665  # an accelerometer's range is 16 g or less


def specific_force_from_imu(msg: Any) -> tuple[float, float]:
    """SCALED_IMU xacc, zacc (mG, body frame) -> the specific force along body x and z (m/s^2)."""
    return msg.xacc * 9.80665e-3, msg.zacc * 9.80665e-3


def airspeed_from_vfr_hud(msg: Any) -> float:
    return float(msg.airspeed)


def height_from_position(msg: Any) -> float:
    """GLOBAL_POSITION_INT.relative_alt (mm above home, home at the sea surface) -> z (m)."""
    return msg.relative_alt / 1000.0


def climb_rate_from_position(msg: Any) -> float:
    """GLOBAL_POSITION_INT.vz (cm/s, down positive) -> climb rate (m/s, up positive)."""
    return -msg.vz / 100.0


def wind_from_north(msg: Any) -> float:
    """WIND (direction the wind comes FROM, deg; speed m/s) -> W, the wind from North (m/s).

    The paper's wind blows from North (direction 0); a wind from another direction is
    projected on that axis. (J1 does not use this projection: it takes the speed and the
    heading against ``wind_from``, ``companion.objective_esc.ObjectiveESC``, as the soaring
    law does.)
    """
    return float(msg.speed) * math.cos(math.radians(msg.direction))


def wind_vector(msg: Any) -> tuple[float, float, float]:
    """WIND -> (W from North as above, speed m/s, direction it comes FROM in rad)."""
    return wind_from_north(msg), float(msg.speed), math.radians(msg.direction)


@dataclass(frozen=True)
class Frame:
    """What one ATTITUDE gives the caller.

    ``kind``: ``sample`` (a complete sample to fly on), ``dropped`` (in order but not
    usable: ``reason`` says why; the caller holds its last setpoint), ``duplicate`` (same
    stamp as the last frame, e.g. a lockstep re-send), ``out_of_order`` (older than the
    last frame) or ``rejected`` (the ATTITUDE itself is unusable, non-finite or
    implausible: its stamp is not trusted, the clock does not move, nothing is answered).
    ``restarted`` is true when the vehicle clock went back (a reboot).
    """

    time_boot_ms: int
    kind: str
    sample: Telemetry | None = None
    reason: str | None = None
    restarted: bool = False


def _plausible(value: float, limit: float) -> bool:
    return abs(value) <= limit


def _refusal(value: float, limit: float) -> str | None:
    """Why a value cannot be used: ``non_finite``, ``implausible`` (beyond +-limit), or None."""
    if not math.isfinite(value):
        return "non_finite"
    return None if abs(value) <= limit else "implausible"


class TelemetryAssembler:
    """Builds one Telemetry per ATTITUDE from the freshest companion messages.

    A message with a non-finite or implausible value is refused on arrival and counted
    (``drops``); the last good value stays in the cache and goes stale in ``max_age_s``.

    Stamped messages (GLOBAL_POSITION_INT, ATTITUDE) are ordered against the last
    accepted frame. VFR_HUD and WIND carry no time: they wait for the next stamped
    message and take its stamp if it is in order (a telemetry tick ends with its
    ATTITUDE), and are discarded with it if it is late, so a reordered or duplicated old
    tick never refreshes the cache. The clock goes back only when a reboot is confirmed
    (``CLOCK_RESET_*``); then caches are cleared and the frame says ``restarted``.
    """

    def __init__(self, max_age_s: float = 0.2, need_wind: bool = True) -> None:
        self.max_age_ms = max_age_s * 1000.0
        self.need_wind = need_wind
        self.drops: Counter[str] = Counter()
        self.samples = 0
        self.resets = 0
        self._last_frame_ms: int | None = None
        self._reset()

    def _reset(self) -> None:
        self._airspeed: tuple[int, float] | None = None
        self._position: tuple[int, float, float, float, float] | None = None  # stamp, z, climb, vn, ve
        self._wind: tuple[int, float, float, float] | None = None  # stamp, W north, speed, from
        self._imu: tuple[int, float, float] | None = None  # stamp, specific force body x, z (optional)
        self._pending: dict[str, tuple[float, ...]] = {}  # unstamped values waiting for a stamp
        self._behind: list[int] = []  # consecutive frames behind the newest (a reboot?)

    def on_message(self, msg: Any) -> Frame | None:
        """Feed any message; returns a Frame for ATTITUDE, None otherwise."""
        kind = msg.get_type()
        if kind == "ATTITUDE":
            return self._on_attitude(msg)
        if kind == "GLOBAL_POSITION_INT":
            z, climb = height_from_position(msg), climb_rate_from_position(msg)
            if not (_plausible(z, MAX_HEIGHT) and _plausible(climb, MAX_CLIMB_RATE)):
                self.drops["implausible"] += 1
                return None
            stamp = msg.time_boot_ms
            if self._last_frame_ms is not None and stamp < self._last_frame_ms:
                self.drops["late_message"] += 1  # a late tick (or a reboot: its ATTITUDEs will say)
                self._pending.clear()
                return None
            self._commit(stamp)
            self._position = (stamp, z, climb, msg.vx / 100.0, msg.vy / 100.0)
        elif kind == "SCALED_IMU":  # optional: a sample without it has no accelerometer, nothing more
            ax, az = specific_force_from_imu(msg)
            if not (_plausible(ax, MAX_SPECIFIC_FORCE) and _plausible(az, MAX_SPECIFIC_FORCE)):
                self.drops["implausible"] += 1
                return None
            if self._last_frame_ms is not None and msg.time_boot_ms < self._last_frame_ms:
                return None  # a late tick's: not used, and no reason to drop the tick's others
            self._imu = (msg.time_boot_ms, ax, az)
        elif kind == "VFR_HUD":
            V = airspeed_from_vfr_hud(msg)
            reason = _refusal(V, MAX_AIRSPEED)
            if reason:
                self.drops[reason] += 1  # the last good airspeed stays (and goes stale in max_age_s)
                return None
            self._pending["VFR_HUD"] = (V,)
        elif kind == "WIND":
            W, speed, direction = wind_vector(msg)
            reason = _refusal(speed, MAX_WIND_SPEED) or _refusal(direction, MAX_ANGLE)
            if reason:
                self.drops[reason] += 1
                return None
            self._pending["WIND"] = (W, speed, direction)
        return None

    def _commit(self, stamp: int) -> None:
        """The waiting unstamped values belong to the tick stamped ``stamp``."""
        if "VFR_HUD" in self._pending:
            self._airspeed = (stamp, *self._pending["VFR_HUD"])  # type: ignore[assignment]
        if "WIND" in self._pending:
            self._wind = (stamp, *self._pending["WIND"])  # type: ignore[assignment]
        self._pending.clear()

    def _reboot_confirmed(self, stamp: int) -> bool:
        """A frame behind the newest: part of a run that confirms a reboot?"""
        if self._behind and stamp <= self._behind[-1]:
            self._behind = []
        self._behind.append(stamp)
        if len(self._behind) < CLOCK_RESET_FRAMES:
            return False
        assert self._last_frame_ms is not None
        return (self._last_frame_ms - self._behind[0] > CLOCK_RESET_MS
                or self._behind[-1] - self._behind[0] >= CLOCK_RESET_RUN_MS)

    def _on_attitude(self, msg: Any) -> Frame:
        stamp = msg.time_boot_ms
        roll, yaw = float(msg.roll), float(msg.yaw)
        if not (math.isfinite(roll) and math.isfinite(yaw)):
            return self._reject(stamp, "non_finite")
        if not (_plausible(roll, MAX_ANGLE) and _plausible(yaw, MAX_ANGLE)):
            return self._reject(stamp, "implausible")
        restarted = False
        last = self._last_frame_ms
        if last is not None and stamp < last:
            if not self._reboot_confirmed(stamp):
                self.drops["out_of_order"] += 1
                self._pending.clear()
                return Frame(stamp, "out_of_order", reason="out_of_order")
            pending = self._pending
            self._reset()
            self._pending = pending  # this tick's own VFR_HUD/WIND
            self.drops["clock_reset"] += 1
            self.resets += 1
            restarted = True
        elif last is not None and stamp == last:
            self.drops["duplicate"] += 1
            self._pending.clear()
            return Frame(stamp, "duplicate", reason="duplicate")
        self._behind = []
        self._last_frame_ms = stamp
        self._commit(stamp)
        reason = self._missing_or_stale(stamp)
        if reason is not None:
            self.drops[reason] += 1
            return Frame(stamp, "dropped", reason=reason, restarted=restarted)
        assert self._airspeed is not None and self._position is not None
        V = self._airspeed[1]
        _, z, climb, v_north, v_east = self._position
        imu = self._imu
        accel = (imu[1], imu[2]) if imu is not None and abs(stamp - imu[0]) <= self.max_age_ms else (math.nan, math.nan)
        sample = Telemetry(
            t=stamp / 1000.0, V=V, z=z, gamma=flight_path_angle(climb, V),
            psi=wrap_angle(heading_from_yaw(yaw)), phi=bank_from_roll(roll),
            wind=self._wind[1] if self._wind is not None else math.nan,
            wind_speed=self._wind[2] if self._wind is not None else math.nan,
            wind_from=self._wind[3] if self._wind is not None else math.nan,
            v_north=v_north, v_east=v_east, accel_x=accel[0], accel_z=accel[1],
        )

        if not sample.is_finite() or (self.need_wind and not math.isfinite(sample.wind)) or not V > 0:
            self.drops["non_finite"] += 1
            return Frame(stamp, "dropped", reason="non_finite", restarted=restarted)
        self.samples += 1
        return Frame(stamp, "sample", sample=sample, restarted=restarted)

    def _reject(self, stamp: int, reason: str) -> Frame:
        self.drops[reason] += 1
        self._pending.clear()
        return Frame(stamp, "rejected", reason=reason)

    def _missing_or_stale(self, stamp: int) -> str | None:
        parts = [self._airspeed, self._position] + ([self._wind] if self.need_wind else [])
        if any(p is None for p in parts):
            return "missing"
        if any(abs(stamp - p[0]) > self.max_age_ms for p in parts):  # type: ignore[index]
            return "stale"  # too old, or stamped ahead of this frame (a forged or corrupted stamp)
        return None
