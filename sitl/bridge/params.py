"""The handful of real ArduPlane parameters the bridge serves over PARAM_* messages.

Names, types and meanings as ArduPlane has them: ROLL_LIMIT_DEG (roll limit of every
stabilised mode and of GUIDED setpoints), GUIDED_TIMEOUT (ArduPlane's "guided_timeout":
external roll setpoints older than this fall back to wings level), SYSID_THISMAV and
SYSID_MYGCS, and the serial-0 stream rates SR0_* (Hz) that REQUEST_DATA_STREAM sets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.bridge.streams import STREAM_GROUP_MESSAGES, StreamSchedule

REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
INT16 = mavlink.MAV_PARAM_TYPE_INT16


@dataclass
class Param:
    name: str
    value: float
    kind: int
    minimum: float
    maximum: float
    read_only: bool = False


class ParamStore:
    """Ordered parameters; SR0_* are views of the stream schedule's group rates."""

    def __init__(self, config: dict[str, Any], sysid: int, streams: StreamSchedule) -> None:
        self._streams = streams
        limits = {"ROLL_LIMIT_DEG": (0.0, 90.0), "GUIDED_TIMEOUT": (0.0, 60.0)}
        self._params = [Param(name, float(config["params"][name]), REAL32, *limits[name])
                        for name in ("ROLL_LIMIT_DEG", "GUIDED_TIMEOUT")]
        self._params += [
            Param("SYSID_THISMAV", float(sysid), INT16, 1, 255, read_only=True),
            Param("SYSID_MYGCS", 255.0, INT16, 1, 255),
        ]
        self._params += [Param(f"SR0_{group}", float(streams.group_rates_hz[group]), INT16, 0, 50)
                         for group in STREAM_GROUP_MESSAGES]
        self._index = {p.name: i for i, p in enumerate(self._params)}

    def __len__(self) -> int:
        return len(self._params)

    def index_of(self, name: str | bytes) -> int | None:
        if isinstance(name, bytes):
            name = name.decode("ascii", "replace")
        return self._index.get(name.rstrip("\x00"))

    def value(self, name: str) -> float:
        return self._params[self._index[name]].value

    def set(self, name: str | bytes, value: float) -> str | None:
        """Set a parameter; returns why it was refused, or None when it took the value."""
        param = self._params[self.index_of(name)]
        if param.read_only:
            return f"{param.name} is read-only here (set vehicle.sysid in the config)"
        if not math.isfinite(value) or not param.minimum <= value <= param.maximum:
            return f"{param.name} = {value!r} outside [{param.minimum:g}, {param.maximum:g}]"
        if param.kind != REAL32:
            value = float(round(value))
        param.value = float(value)
        if param.name.startswith("SR0_"):
            self._streams.set_group_rate(param.name[4:], int(value))
        return None

    def set_stream_rate(self, group: str, rate_hz: float) -> None:
        rate = int(max(0, min(50, rate_hz)))
        self._params[self._index[f"SR0_{group}"]].value = float(rate)
        self._streams.set_group_rate(group, rate)

    def param_value(self, index: int) -> Any:
        p = self._params[index]
        return mavlink.MAVLink_param_value_message(p.name.encode(), p.value, p.kind, len(self._params), index)
