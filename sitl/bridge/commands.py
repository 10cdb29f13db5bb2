"""COMMAND_LONG / COMMAND_INT handling: every command gets a result, unknown ones UNSUPPORTED.

``run_command`` returns ``(MAV_RESULT, messages to send before the COMMAND_ACK)``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.bridge import telemetry_out
from sitl.bridge.streams import MESSAGE_IDS, NAMES_BY_ID

if TYPE_CHECKING:
    from sitl.bridge.vehicle import Vehicle

ACCEPTED = mavlink.MAV_RESULT_ACCEPTED
UNSUPPORTED = mavlink.MAV_RESULT_UNSUPPORTED
FAILED = mavlink.MAV_RESULT_FAILED
DENIED = mavlink.MAV_RESULT_DENIED


def _params(msg: Any) -> tuple[float, float, float, float]:
    return msg.param1, msg.param2, msg.param3, msg.param4


def _do_set_mode(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    p1, p2, _, _ = _params(msg)
    if not (math.isfinite(p1) and math.isfinite(p2)):
        return FAILED, []
    result = vehicle._mode_request(p1, p2)
    return result, [vehicle.heartbeat_now()] if result == ACCEPTED else []


def _set_message_interval(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    p1, p2, _, _ = _params(msg)
    if not (math.isfinite(p1) and math.isfinite(p2)):
        return FAILED, []
    name = NAMES_BY_ID.get(int(p1))
    if name is None:
        return FAILED, []  # not a message this vehicle streams
    vehicle.streams.set_interval_us(name, p2)
    return ACCEPTED, []


def _get_message_interval(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    p1 = msg.param1
    name = NAMES_BY_ID.get(int(p1)) if math.isfinite(p1) else None
    if name is None:
        return FAILED, []
    interval = vehicle.streams.achieved_interval_us(name)
    return ACCEPTED, [mavlink.MAVLink_message_interval_message(MESSAGE_IDS[name], int(round(interval)))]


def _requested_message(vehicle: Vehicle, message_id: int) -> Any | None:
    if message_id == mavlink.MAVLINK_MSG_ID_HOME_POSITION:
        return telemetry_out.home_position(vehicle)
    if message_id == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
        return telemetry_out.autopilot_version()
    name = NAMES_BY_ID.get(message_id)
    if name is not None and vehicle.last_frame is not None:
        return telemetry_out.encode(name, vehicle.last_frame)
    return None


def _request_message(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    p1 = msg.param1
    reply = _requested_message(vehicle, int(p1)) if math.isfinite(p1) else None
    return (ACCEPTED, [reply]) if reply is not None else (FAILED, [])


def _get_home_position(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    return ACCEPTED, [telemetry_out.home_position(vehicle)]


def _autopilot_capabilities(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    return ACCEPTED, [telemetry_out.autopilot_version()]


def _arm_disarm(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    # The glider is launched in flight and stays armed: arming is a no-op, disarming refused.
    return (ACCEPTED, []) if msg.param1 == 1 else (DENIED, [])


COMMANDS = {
    mavlink.MAV_CMD_DO_SET_MODE: _do_set_mode,
    mavlink.MAV_CMD_SET_MESSAGE_INTERVAL: _set_message_interval,
    mavlink.MAV_CMD_GET_MESSAGE_INTERVAL: _get_message_interval,
    mavlink.MAV_CMD_REQUEST_MESSAGE: _request_message,
    mavlink.MAV_CMD_GET_HOME_POSITION: _get_home_position,
    mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: _autopilot_capabilities,
    mavlink.MAV_CMD_COMPONENT_ARM_DISARM: _arm_disarm,
}


def run_command(vehicle: Vehicle, msg: Any, now_ms: int) -> tuple[int, list[Any]]:
    handler = COMMANDS.get(msg.command)
    if handler is None:
        return UNSUPPORTED, []
    return handler(vehicle, msg, now_ms)
