"""A minimal companion stand-in: answers every ATTITUDE with one SET_ATTITUDE_TARGET.

It follows the lockstep contract (setpoint stamped with the ATTITUDE's time_boot_ms,
type_mask 0b11000110, quaternion of (roll, 0, 0), target 1/1). Used by the bridge's
tests and its benchmark; ``bank_schedule(t_s) -> rad`` chooses the roll it asks for.
"""

from __future__ import annotations

import select
import time
from collections.abc import Callable
from typing import Any

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from companion.telemetry import roll_quaternion

TYPE_MASK_ROLL_ONLY = 0b11000110
GUIDED = 15


class Responder:
    def __init__(self, connect: str, bank_schedule: Callable[[float], float] = lambda t: 0.0,
                 sysid: int = 1, compid: int = 191, target: tuple[int, int] = (1, 1),
                 signing_key: bytes | None = None) -> None:
        self.conn = mavutil.mavlink_connection(connect, source_system=sysid, source_component=compid)
        self.mav = mavlink.MAVLink(self.conn, srcSystem=sysid, srcComponent=compid)
        self.mav.robust_parsing = True
        if signing_key is not None:
            self.mav.signing.secret_key = signing_key
            self.mav.signing.sign_outgoing = True
            self.mav.signing.link_id = 1
            self.mav.signing.timestamp = int(max(0.0, time.time() - 1420070400) * 100_000)
        self.bank_schedule = bank_schedule
        self.target = target
        self.received: dict[str, int] = {}
        self.last: dict[str, Any] = {}
        self.setpoints_sent = 0
        self.params: dict[str, float] = {}  # every PARAM_VALUE seen
        self.answer = True

    def send(self, msg: Any) -> None:
        self.mav.send(msg)

    def heartbeat(self) -> None:
        self.send(mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_ONBOARD_CONTROLLER,
                                                    mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3))

    def command(self, command: int, *params: float) -> None:
        p = list(params) + [0.0] * (7 - len(params))
        self.send(mavlink.MAVLink_command_long_message(*self.target, command, 0, *p))

    def set_guided(self) -> None:
        self.command(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, GUIDED)

    def set_interval(self, message_id: int, interval_us: float) -> None:
        self.command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, message_id, interval_us)

    def setpoint(self, time_boot_ms: int, roll: float) -> None:
        self.send(mavlink.MAVLink_set_attitude_target_message(
            time_boot_ms, *self.target, TYPE_MASK_ROLL_ONLY, roll_quaternion(roll), 0.0, 0.0, 0.0, 0.0))
        self.setpoints_sent += 1

    def poll(self, timeout_s: float = 0.0) -> list[Any]:
        """Read what arrived (waiting up to ``timeout_s`` for the first datagram); answer ATTITUDEs."""
        if timeout_s > 0:
            select.select([self.conn.port], [], [], timeout_s)
        out = []
        while True:
            data = self.conn.recv()
            if not data:
                break
            for msg in self.mav.parse_buffer(data) or []:
                kind = msg.get_type()
                self.received[kind] = self.received.get(kind, 0) + 1
                self.last[kind] = msg
                if kind == "PARAM_VALUE":
                    self.params[msg.param_id] = msg.param_value
                out.append(msg)
                if kind == "ATTITUDE" and self.answer:
                    self.setpoint(msg.time_boot_ms, self.bank_schedule(msg.time_boot_ms / 1000.0))
        return out

    def run_until(self, predicate: Callable[[], bool], timeout_s: float, heartbeat_s: float = 0.5) -> bool:
        """Poll (with a HEARTBEAT every ``heartbeat_s`` of wall time) until ``predicate()`` or timeout."""
        end = time.monotonic() + timeout_s
        next_heartbeat = 0.0
        while time.monotonic() < end:
            now = time.monotonic()
            if now >= next_heartbeat:
                self.heartbeat()
                next_heartbeat = now + heartbeat_s
            self.poll(min(0.05, max(0.0, end - now)))
            if predicate():
                return True
        return predicate()

    def close(self) -> None:
        self.conn.close()
