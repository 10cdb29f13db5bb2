"""A cheaper MAVLink 2 encoder for the bridge's per-tick telemetry (unsigned, scalar fields only).

Byte for byte what pymavlink's ``MAVLink.send`` writes (tests compare them), at about half
the cost: one precompiled struct per message type, the header in one pack and fastcrc on
the whole frame, without pymavlink's per-message header objects. Signed links and
messages with array fields go through pymavlink itself.
"""

from __future__ import annotations

import struct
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
