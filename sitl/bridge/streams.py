"""Which telemetry message is due at which tick: ArduPilot stream groups plus per-message intervals.

A message's rate comes from MAV_CMD_SET_MESSAGE_INTERVAL if one was set for it, else from
its stream group's SR0_* rate (which REQUEST_DATA_STREAM also sets). Rates are quantised
to whole telemetry ticks; a tick's messages come out with ATTITUDE last (the lockstep
contract: a client answers each ATTITUDE once the whole frame is in).
"""

from __future__ import annotations

# The streamed messages in send order: ATTITUDE last.
STREAMED = ("HEARTBEAT", "SYS_STATUS", "SYSTEM_TIME", "GLOBAL_POSITION_INT", "LOCAL_POSITION_NED",
            "VFR_HUD", "WIND", "NAV_CONTROLLER_OUTPUT", "ATTITUDE")

MESSAGE_IDS = {"HEARTBEAT": 0, "SYS_STATUS": 1, "SYSTEM_TIME": 2, "ATTITUDE": 30,
               "GLOBAL_POSITION_INT": 33, "LOCAL_POSITION_NED": 32, "NAV_CONTROLLER_OUTPUT": 62,
               "VFR_HUD": 74, "WIND": 168}
NAMES_BY_ID = {v: k for k, v in MESSAGE_IDS.items()}

# ArduPilot's stream groups (GCS_MAVLink, ArduPlane) restricted to what the bridge emits.
STREAM_GROUP_MESSAGES = {
    "EXT_STAT": ("SYS_STATUS", "NAV_CONTROLLER_OUTPUT"),
    "POSITION": ("GLOBAL_POSITION_INT", "LOCAL_POSITION_NED"),
    "EXTRA1": ("ATTITUDE",),
    "EXTRA2": ("VFR_HUD",),
    "EXTRA3": ("WIND", "SYSTEM_TIME"),
}
GROUP_OF = {msg: group for group, msgs in STREAM_GROUP_MESSAGES.items() for msg in msgs}

# MAV_DATA_STREAM ids of REQUEST_DATA_STREAM -> group (0 = all).
DATA_STREAM_IDS = {2: "EXT_STAT", 6: "POSITION", 10: "EXTRA1", 11: "EXTRA2", 12: "EXTRA3"}

DISABLED = -1


class StreamSchedule:
    """Per-message intervals in microseconds and the tick at which each is next due."""

    def __init__(self, tick_rate_hz: float, heartbeat_rate_hz: float, group_rates_hz: dict[str, int]) -> None:
        self.tick_us = 1e6 / tick_rate_hz
        self.group_rates_hz = dict(group_rates_hz)
        self._default_heartbeat_us = 1e6 / heartbeat_rate_hz
        self._override_us: dict[str, float] = {}
        self._period_ticks: dict[str, int] = {}
        self._next_tick: dict[str, int] = {name: 0 for name in STREAMED}
        self._tick = 0
        self._recompute()

    # --- rates --------------------------------------------------------------------------
    def default_interval_us(self, name: str) -> float:
        """Interval without an override: the group's rate, DISABLED when that is 0 Hz."""
        if name == "HEARTBEAT":
            return self._default_heartbeat_us
        rate = self.group_rates_hz[GROUP_OF[name]]
        return 1e6 / rate if rate > 0 else DISABLED

    def interval_us(self, name: str) -> float:
        return self._override_us.get(name, self.default_interval_us(name))

    def set_interval_us(self, name: str, interval_us: float) -> None:
        """MAV_CMD_SET_MESSAGE_INTERVAL: -1 disables, 0 restores the default, > 0 sets it."""
        if interval_us == 0:
            self._override_us.pop(name, None)
        elif interval_us < 0:
            self._override_us[name] = DISABLED
        else:
            self._override_us[name] = float(interval_us)
        self._recompute()
        self._next_tick[name] = self._tick

    def set_group_rate(self, group: str, rate_hz: int) -> None:
        """REQUEST_DATA_STREAM / SR0_*: the group's rate in Hz (0 stops it)."""
        self.group_rates_hz[group] = max(0, int(rate_hz))
        self._recompute()
        for name in STREAM_GROUP_MESSAGES[group]:
            self._next_tick[name] = self._tick

    def _recompute(self) -> None:
        for name in STREAMED:
            interval = self.interval_us(name)
            self._period_ticks[name] = 0 if interval < 0 else max(1, round(interval / self.tick_us))

    def achieved_interval_us(self, name: str) -> float:
        """The interval actually flown after quantisation to ticks (DISABLED if off)."""
        ticks = self._period_ticks[name]
        return DISABLED if ticks == 0 else ticks * self.tick_us

    # --- per tick -------------------------------------------------------------------------
    def due(self, tick: int) -> list[str]:
        """Names due at ``tick`` in send order (ATTITUDE last); marks them sent."""
        self._tick = tick
        out = []
        for name in STREAMED:
            period = self._period_ticks[name]
            if period and tick >= self._next_tick[name]:
                out.append(name)
                self._next_tick[name] = tick + period
        return out

    def all_enabled(self) -> list[str]:
        """Every enabled message in send order (the frame re-sent while waiting for a client)."""
        return [name for name in STREAMED if self._period_ticks[name]]
