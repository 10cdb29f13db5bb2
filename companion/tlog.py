"""A tlog writer: each message as an 8-byte big-endian timestamp (microseconds) + its raw packet.

The standard format of MAVProxy and ``mavlogdump.py``. Every record goes to the kernel in
one ``os.write`` the moment it is logged, so the file is readable to the last message
whatever ends the process (SIGINT, SIGTERM, even SIGKILL).
"""

from __future__ import annotations

import os
import struct
import time
from pathlib import Path

_STAMP = struct.Struct(">Q")


class TlogWriter:
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._fd: int | None = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self.records = 0

    def write(self, packet: bytes, unix_time_s: float | None = None) -> None:
        if self._fd is None:
            return
        stamp = int((time.time() if unix_time_s is None else unix_time_s) * 1e6)
        os.write(self._fd, _STAMP.pack(stamp) + bytes(packet))
        self.records += 1

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "TlogWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
