"""ArduPilot's JSON physics protocol (libraries/SITL/SIM_JSON.cpp), as a pure codec: the first piece of issue 11's JSON mode.

ArduPilot started with ``--model JSON:127.0.0.1`` sends, every physics step, one UDP
packet to port 9002 (+10 per ``-I``): little-endian uint16 magic (18458 for 16 servo
channels, 29569 for 32), uint16 frame rate, uint32 frame count, then the PWM values
(uint16, microseconds). The physics answers each with one JSON object on its own line,
compact (ArduPilot's parser is strict about spaces), and ArduPilot advances one frame
per answer: lockstep. This module only encodes and decodes; the process that runs the
JSBSim albatross behind it is ``sitl.bridge.json_loop`` (``python -m sitl bridge --json``).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from typing import Sequence

MAGIC_16 = 18458
MAGIC_32 = 29569
_HEADER = struct.Struct("<HHI")


@dataclass(frozen=True)
class ServoFrame:
    frame_rate: int
    frame_count: int
    pwm: tuple[int, ...]


def decode_servo_packet(data: bytes) -> ServoFrame:
    """One servo packet -> its frame; ValueError on a wrong magic or length."""
    if len(data) < _HEADER.size:
        raise ValueError(f"servo packet of {len(data)} bytes is shorter than its header")
    magic, rate, count = _HEADER.unpack_from(data)
    channels = {MAGIC_16: 16, MAGIC_32: 32}.get(magic)
    if channels is None:
        raise ValueError(f"servo packet magic {magic}, expected {MAGIC_16} or {MAGIC_32}")
    need = _HEADER.size + 2 * channels
    if len(data) != need:
        raise ValueError(f"servo packet of {len(data)} bytes, expected {need} for {channels} channels")
    return ServoFrame(rate, count, struct.unpack_from(f"<{channels}H", data, _HEADER.size))


def encode_servo_packet(frame: ServoFrame) -> bytes:
    """The packet ArduPilot would send (tests, and a peer that replays one)."""
    magic = MAGIC_16 if len(frame.pwm) == 16 else MAGIC_32
    return _HEADER.pack(magic, frame.frame_rate, frame.frame_count) + struct.pack(f"<{len(frame.pwm)}H", *frame.pwm)


def pwm_to_unit(pwm: int, low: int = 1000, trim: int = 1500, high: int = 2000) -> float:
    """A servo PWM -> [-1, 1] about its trim (0 for an unused channel, PWM 0)."""
    if pwm <= 0:
        return 0.0
    x = (pwm - trim) / (high - trim) if pwm >= trim else (pwm - trim) / (trim - low)
    return max(-1.0, min(1.0, x))


def _finite(name: str, values: Sequence[float], n: int) -> list[float]:
    out = [float(v) for v in values]
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise ValueError(f"{name} must be {n} finite numbers, got {values!r}")
    return out


def encode_state(timestamp: float, gyro: Sequence[float], accel_body: Sequence[float],
                 position: Sequence[float], velocity: Sequence[float], attitude: Sequence[float],
                 airspeed: float | None = None) -> bytes:
    """The answer to one servo frame: compact JSON on its own line.

    gyro body rad/s; accel_body body m/s^2 (specific force, about -9.81 on z at rest);
    position NED m from home; velocity NED m/s; attitude [roll, pitch, yaw] rad.
    """
    state = {"timestamp": float(timestamp),
             "imu": {"gyro": _finite("gyro", gyro, 3), "accel_body": _finite("accel_body", accel_body, 3)},
             "position": _finite("position", position, 3),
             "velocity": _finite("velocity", velocity, 3),
             "attitude": _finite("attitude", attitude, 3)}
    if airspeed is not None:
        state["airspeed"] = float(airspeed)
    return b"\n" + json.dumps(state, separators=(",", ":")).encode() + b"\n"
