"""What a flight against ArduPlane SITL showed, from its tlogs: roll tracking, stream rate, GUIDED timeout.

Pure functions over decoded messages (``read_messages`` is the one reader): the
companion's tlog gives ATTITUDE (the flown roll), NAV_CONTROLLER_OUTPUT (ArduPlane's
demanded roll, ``nav_roll``), the COMMAND_ACKs of the stream requests and the
companion's own SET_ATTITUDE_TARGETs; the ground-station tlog (``gcs.tlog``) covers the
seconds after the companion has gone, when ArduPlane's 3 s GUIDED attitude timeout runs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any


def read_messages(path: Path, kinds: tuple[str, ...]) -> list[Any]:
    from companion.link import mavutil

    conn = mavutil.mavlink_connection(str(path))
    out = []
    while True:
        msg = conn.recv_match(type=list(kinds))
        if msg is None:
            return out
        out.append(msg)


def stamped(messages: list[Any]) -> list[tuple[float, Any]]:
    """Each message with the vehicle time of the latest ATTITUDE before it (s)."""
    t = None
    out = []
    for m in messages:
        if m.get_type() == "ATTITUDE":
            t = m.time_boot_ms / 1000.0
        if t is not None:
            out.append((t, m))
    return out


def roll_tracking_deg(messages: list[Any], skip_s: float = 1.0) -> tuple[float, int]:
    """Mean |roll - nav_roll| (deg) over NAV_CONTROLLER_OUTPUTs paired with the ATTITUDE before them."""
    roll = None
    errors = []
    t0 = None
    for t, m in stamped(messages):
        t0 = t if t0 is None else t0
        if m.get_type() == "ATTITUDE":
            roll = math.degrees(m.roll)
        elif m.get_type() == "NAV_CONTROLLER_OUTPUT" and roll is not None and t - t0 >= skip_s:
            errors.append(abs(roll - m.nav_roll))
    return (sum(errors) / len(errors) if errors else math.nan), len(errors)


def attitude_rate_hz(messages: list[Any]) -> float:
    ts = [m.time_boot_ms / 1000.0 for m in messages if m.get_type() == "ATTITUDE"]
    return (len(ts) - 1) / (ts[-1] - ts[0]) if len(ts) > 2 and ts[-1] > ts[0] else math.nan


def interval_acks(messages: list[Any]) -> list[int]:
    """MAV_RESULTs of the COMMAND_ACKs to MAV_CMD_SET_MESSAGE_INTERVAL (511)."""
    return [m.result for m in messages if m.get_type() == "COMMAND_ACK" and m.command == 511]


def last_setpoint(messages: list[Any]) -> tuple[float, float]:
    """(vehicle time s, NED roll deg) of the companion's last SET_ATTITUDE_TARGET."""
    sp = [m for m in messages if m.get_type() == "SET_ATTITUDE_TARGET"]
    if not sp:
        raise ValueError("no SET_ATTITUDE_TARGET in the tlog")
    w, x, y, z = sp[-1].q
    roll = math.degrees(math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
    return sp[-1].time_boot_ms / 1000.0, roll


def hold_after_last_setpoint_s(gcs_messages: list[Any], t_last: float, roll_deg: float,
                               tolerance_deg: float = 1.5) -> float | None:
    """How long ArduPlane's nav_roll stayed at the last commanded roll after it (None: never left)."""
    for t, m in stamped(gcs_messages):
        if m.get_type() == "NAV_CONTROLLER_OUTPUT" and t > t_last and abs(m.nav_roll - roll_deg) > tolerance_deg:
            return t - t_last
    return None


def mode_changes(messages: list[Any]) -> list[dict[str, Any]]:
    """ArduPlane's flight modes as its HEARTBEATs on a link said them: each change once, with the vehicle
    time of the latest ATTITUDE before it (s; None before the first), the mode's name and number."""
    from companion.link import mavlink, mavutil

    names = mavutil.mode_mapping_bynumber(mavlink.MAV_TYPE_FIXED_WING) or {}
    out: list[dict[str, Any]] = []
    t = None
    for m in messages:
        if m.get_type() == "ATTITUDE":
            t = m.time_boot_ms / 1000.0
        elif m.get_type() == "HEARTBEAT" and m.type == mavlink.MAV_TYPE_FIXED_WING \
                and m.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA:
            if not out or out[-1]["number"] != m.custom_mode:
                out.append({"t": t, "mode": names.get(m.custom_mode, str(m.custom_mode)), "number": m.custom_mode})
    return out
