"""Cheaper MAVLink 2 encoding and decoding for the bridge's hot path (unsigned frames only).

Byte for byte what pymavlink writes and reads (tests compare them): ``TelemetryPacker``
turns a tick's streamed messages straight from the frame into one buffer (one
precompiled struct per message type, no message objects); ``FastPacker`` packs other
pymavlink message objects with scalar fields; ``parse_setpoints`` reads a datagram made
only of valid SET_ATTITUDE_TARGET frames. Signed links, arrays and anything unusual go
through pymavlink itself.
"""

from __future__ import annotations

import inspect
import operator
import struct
from collections.abc import Callable, Iterable
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink

try:
    from fastcrc.crc16 import mcrf4xx as _crc
except ImportError:  # pymavlink's own fallback
    def _crc(data: bytes, start: int) -> int:
        crc = mavlink.x25crc(data)
        return crc.crc

_HEADER = struct.Struct("<BBBBBBBHB")
_CRC = struct.Struct("<H")


class FastPacker:
    def __init__(self, mav: Any) -> None:
        self.mav = mav
        self._specs: dict[type, tuple | None] = {}

    def _spec(self, cls: type) -> tuple | None:
        if cls not in self._specs:
            lengths = getattr(cls, "array_lengths", None) or []
            if any(lengths) or "s" in cls.unpacker.format:
                self._specs[cls] = None  # arrays or strings: leave them to pymavlink
            else:
                self._specs[cls] = (struct.Struct(cls.unpacker.format), tuple(cls.ordered_fieldnames),
                                    bytes([cls.crc_extra]), cls.id & 0xFFFF, cls.id >> 16)
        return self._specs[cls]

    def pack(self, msg: Any) -> bytes | None:
        """The frame for ``msg`` (and the sequence number advanced), or None if it is not eligible."""
        mav = self.mav
        if mav.signing.sign_outgoing:
            return None
        spec = self._spec(type(msg))
        if spec is None:
            return None
        packer, fields, crc_extra, id_low, id_high = spec
        payload = packer.pack(*[getattr(msg, f) for f in fields]).rstrip(b"\0") or b"\0"
        frame = _HEADER.pack(0xFD, len(payload), 0, 0, mav.seq, mav.srcSystem, mav.srcComponent,
                             id_low, id_high) + payload
        frame += _CRC.pack(_crc(frame[1:] + crc_extra, 0xFFFF))
        mav.seq = (mav.seq + 1) % 256
        mav.total_packets_sent += 1
        mav.total_bytes_sent += len(frame)
        return frame


_MAGIC = b"\xfd"


class TelemetryPacker:
    """A tick's streamed messages as one buffer, from ``{name: (pymavlink class, args(frame))}``.

    ``args(frame)`` gives the message's constructor arguments (what the pymavlink object
    would hold); they are packed in wire order with the class's own struct, so the bytes
    are those of ``cls(*args(frame)).pack(mav)`` with the link's sequence numbers.
    """

    def __init__(self, mav: Any, streamed: dict[str, tuple[type, Callable[[Any], tuple]]]) -> None:
        self.mav = mav
        self._specs: dict[str, tuple] = {}
        for name, (cls, args) in streamed.items():
            if any(n != 1 for n in cls.lengths) or "s" in cls.unpacker.format:
                raise ValueError(f"{name}: array or string fields are not for the direct encoder")
            declared = list(cls.fieldnames)
            params = list(inspect.signature(cls.__init__).parameters.values())[1:]
            defaults = tuple(p.default for p in params if p.default is not inspect.Parameter.empty)
            wire = [declared.index(f) for f in cls.ordered_fieldnames]
            getter = None if wire == list(range(len(declared))) else operator.itemgetter(*wire)
            suffix = bytes((mav.srcSystem, mav.srcComponent, cls.id & 0xFF, (cls.id >> 8) & 0xFF, cls.id >> 16))
            self._specs[name] = (args, defaults, getter, struct.Struct(cls.unpacker.format).pack, suffix,
                                 bytes([cls.crc_extra]))

    def pack(self, names: Iterable[str], frame: Any) -> bytes:
        """The frames of ``names`` (in that order) for ``frame``; advances the sequence number."""
        mav = self.mav
        specs = self._specs
        seq = mav.seq
        parts = []
        for name in names:
            args, defaults, getter, pack, suffix, crc_extra = specs[name]
            values = args(frame)
            if defaults:
                values += defaults
            if getter is not None:
                values = getter(values)
            payload = pack(*values).rstrip(b"\0") or b"\0"
            body = bytes((len(payload), 0, 0, seq)) + suffix + payload
            parts.append(_MAGIC + body + _CRC.pack(_crc(body + crc_extra, 0xFFFF)))
            seq = (seq + 1) % 256
        data = b"".join(parts)
        mav.seq = seq
        mav.total_packets_sent += len(parts)
        mav.total_bytes_sent += len(data)
        return data


SET_ATTITUDE_TARGET_ID = mavlink.MAVLINK_MSG_ID_SET_ATTITUDE_TARGET
_SETPOINT = struct.Struct(mavlink.MAVLink_set_attitude_target_message.unpacker.format)
_SETPOINT_SIZE = _SETPOINT.size
_SETPOINT_CRC_EXTRA = bytes([mavlink.MAVLink_set_attitude_target_message.crc_extra])
if _SETPOINT.format != "<I4fffffBBB":  # the unpacking below relies on this wire layout
    raise ImportError(f"unexpected SET_ATTITUDE_TARGET layout {_SETPOINT.format!r}")


def parse_setpoints(data: bytes) -> list[tuple] | None:
    """The SET_ATTITUDE_TARGETs of a datagram made only of valid, unsigned MAVLink 2 ones, else None.

    Each as ``(src_system, src_component, time_boot_ms, target_system, target_component,
    type_mask, [w, x, y, z])``, the values pymavlink would decode. None (let pymavlink
    parse it) for anything else: another message, a signature or other incompat flag,
    MAVLink 1, a bad CRC, a truncated or trailing frame.
    """
    n = len(data)
    i = 0
    out = []
    while i < n:
        if n - i < 12 or data[i] != 0xFD or data[i + 2] != 0:
            return None
        length = data[i + 1]
        end = i + 12 + length
        if end > n or data[i + 7] != SET_ATTITUDE_TARGET_ID or data[i + 8] or data[i + 9]:
            return None
        if _crc(data[i + 1:end - 2] + _SETPOINT_CRC_EXTRA, 0xFFFF) != data[end - 2] | (data[end - 1] << 8):
            return None
        payload = data[i + 10:i + 10 + min(length, _SETPOINT_SIZE)]
        if length < _SETPOINT_SIZE:
            payload += bytes(_SETPOINT_SIZE - length)  # MAVLink 2 trims trailing zeros
        t = _SETPOINT.unpack(payload)
        out.append((data[i + 5], data[i + 6], t[0], t[9], t[10], t[11], [t[1], t[2], t[3], t[4]]))
        i = end
    return out
