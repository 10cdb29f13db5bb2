"""The bridge's main loop: telemetry ticks, physics steps, and lockstep or real-time pacing.

Each tick k at plant time t_k: read input, send the due telemetry (ATTITUDE last, all
stamped time_boot_ms = round(t_k * 1000)), then in lockstep wait for a setpoint stamped
>= t_k (or count a missed frame after the timeout), then advance the plant by a whole
number of physics steps to t_{k+1}. Real time paces ticks to the wall clock and never
waits for setpoints. Before a client's first HEARTBEAT the sim does not advance. With
sensors configured, every frame reports the measured state (``sitl.bridge.sensors``).
A planned reboot (``Reboot``) restarts the vehicle in flight: silent for a while (the
glider flies on wings level, input is ignored), then a fresh ``Vehicle`` (mode, parameters,
stream rates as configured, no setpoint) whose ``time_boot_ms`` counts from the reboot.
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable

from sitl.bridge.link import Link
from sitl.bridge.sensors import Sensors
from sitl.bridge.telemetry_out import Frame
from sitl.bridge.vehicle import DROP_REASONS, Vehicle
from sitl.plants.base import Plant

log = logging.getLogger("sitl.bridge")


@dataclass
class Pacing:
    steps_per_tick: int
    lockstep: bool
    timeout_s: float = 1.0
    resend_before_heartbeat_s: float = 0.0  # 0: every timeout_s
    spin_s: float = 0.0  # lockstep: busy-poll this long before blocking in select
    latency_s: float = 0.0  # lockstep: a setpoint stamped >= t_k - latency_s releases frame k
    duration_s: float | None = None
    wait_for_heartbeat: bool = True
    report_interval_s: float = 10.0


@dataclass
class Reboot:
    """Vehicle reboots in flight: at these plant times (s), silent for ``silent_s``, then a
    new vehicle from ``new_vehicle()`` on a clock that starts at the reboot."""

    at_s: list[float]
    silent_s: float
    new_vehicle: Callable[[], Vehicle]


@dataclass
class Summary:
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    cpu_time_s: float = 0.0  # the bridge process's CPU time over the same span
    ditch_time_s: float | None = None
    frames_sent: int = 0
    messages_sent: int = 0
    missed_frames: int = 0
    setpoints_accepted: int = 0
    setpoints_outside_guided: int = 0
    guided_timeouts: int = 0
    reboots: int = 0
    dropped: dict[str, int] = field(default_factory=dict)
    lockstep: bool = False
    stopped_by: str = "end"

    @property
    def realtime_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else 0.0

    def line(self) -> str:
        ditched = "no" if self.ditch_time_s is None else f"yes@{self.ditch_time_s:.3f}s"
        dropped = " ".join(f"{k}={v}" for k, v in self.dropped.items())
        return (f"bridge summary: mode={'lockstep' if self.lockstep else 'realtime'} "
                f"sim_time={self.sim_time_s:.3f}s wall={self.wall_time_s:.2f}s cpu={self.cpu_time_s:.2f}s "
                f"rate={self.realtime_factor:.1f}x_realtime ditched={ditched} frames={self.frames_sent} "
                f"messages={self.messages_sent} missed_lockstep_frames={self.missed_frames} "
                f"setpoints={self.setpoints_accepted} setpoints_outside_guided={self.setpoints_outside_guided} "
                f"guided_timeouts={self.guided_timeouts} reboots={self.reboots} "
                f"dropped={sum(self.dropped.values())} ({dropped}) end={self.stopped_by}")


class Bridge:
    """Owns the plant, the vehicle and the link for one flight."""

    def __init__(self, plant: Plant, vehicle: Vehicle, link: Link, pacing: Pacing,
                 sensors: Sensors | None = None, reboot: Reboot | None = None) -> None:
        self.plant = plant
        self.sensors = sensors if sensors is not None and not sensors.perfect else None
        self.vehicle = vehicle
        self.reboot = reboot
        self._reboots_due = sorted(reboot.at_s) if reboot is not None else []
        self.reboots = 0
        self.boot_t = 0.0  # plant time of the last (re)boot: time_boot_ms counts from it
        self._earlier = Counter()  # the counters of the vehicles before a reboot
        self.link = link
        self.pacing = pacing
        self.tick_s = 1.0 / (1e6 / vehicle.streams.tick_us)
        self.stop_reason: str | None = None
        self.frames_sent = 0
        self.missed_frames = 0
        self._start_unix_us = int(time.time() * 1e6)
        self._boot_unix_us = self._start_unix_us
        self._wall_start: float | None = None
        self._frame_had_peer = False
        self._cpu_start = 0.0
        self._last_report = time.perf_counter()

    def close(self) -> None:
        self.link.close()
        self.plant.close()

    def request_stop(self, reason: str) -> None:
        self.stop_reason = reason

    # --- pieces of a tick -----------------------------------------------------------------------
    def now_ms(self) -> int:
        return int(round((self.plant.t - self.boot_t) * 1000.0))

    def _reboot(self) -> None:
        """The autopilot restarts: silence, then a new vehicle on a clock from zero."""
        assert self.reboot is not None
        self._reboots_due.pop(0)
        old = self.vehicle
        self._earlier.update(setpoints_accepted=old.setpoints_accepted,
                             setpoints_outside_guided=old.setpoints_outside_guided,
                             guided_timeouts=old.guided_timeouts, **old.dropped)
        self.reboots += 1
        self.boot_t = self.plant.t
        log.warning("vehicle reboot at t=%.3f s: silent for %g s, then time_boot_ms from 0",
                    self.plant.t, self.reboot.silent_s)
        silent_ticks = int(round(self.reboot.silent_s / self.tick_s))
        for _ in range(silent_ticks):
            self.link.read()  # nobody listens while the autopilot boots
            for _ in range(self.pacing.steps_per_tick):
                self.plant.step(0.0)
        self.vehicle = self.reboot.new_vehicle()
        self._boot_unix_us = self._start_unix_us + int(self.boot_t * 1e6)

    def poll(self) -> None:
        """Handle everything that arrived; replies go out at once."""
        msgs = self.link.read()
        if not msgs:
            return
        now = self.now_ms()
        vehicle = self.vehicle
        replies: list[Any] = []
        for msg in msgs:
            if type(msg) is tuple:  # a setpoint the link decoded itself; never any reply
                vehicle.handle_setpoint(msg, now)
            else:
                replies.extend(vehicle.handle(msg, now))
        if replies:
            self.link.send_now(replies)

    def send_frame(self, names: list[str]) -> bool:
        """Send these messages of the current frame; True if ATTITUDE was among them."""
        state = self.plant.state()
        if self.sensors is not None:
            state = self.sensors.measure(state)  # what the autopilot's sensors and estimators report
        self.vehicle.ditched = self.plant.ditched
        frame = Frame(self.now_ms(), state, self.vehicle, self._boot_unix_us)
        self.vehicle.last_frame = frame
        self.link.send_telemetry(names, frame)
        self._frame_had_peer = self.link.has_peer()
        self.frames_sent += 1
        return "ATTITUDE" in names

    def _wait_for_client(self) -> None:
        """No advance before a client's HEARTBEAT; the frame is re-sent every timeout (or resend interval)."""
        resend = self.pacing.resend_before_heartbeat_s or self.pacing.timeout_s
        start = time.perf_counter()
        deadline = start + resend
        next_log = start + self.pacing.timeout_s
        while self.vehicle.client_heartbeats == 0 and self.stop_reason is None:
            now = time.perf_counter()
            if now >= deadline:
                self.send_frame(self.vehicle.streams.all_enabled())
                deadline = now + resend
                if now >= next_log:  # once per timeout_s however often the frame goes out
                    log.info("waiting for a client HEARTBEAT")
                    next_log = now + self.pacing.timeout_s
            self.link.wait(deadline - now)
            self.poll()
        if self.vehicle.client_heartbeats and self.pacing.lockstep and not self._frame_had_peer:
            # listening (udpin): the frame went out before anyone was there; send it to the newcomer now
            self.send_frame(self.vehicle.streams.all_enabled())

    def _wait_for_setpoint(self, frame_ms: int) -> None:
        # Wait first, then read: select returns at once if the setpoint is already there,
        # and saves the read that would find nothing while the client is still working.
        deadline = time.perf_counter() + self.pacing.timeout_s
        vehicle = self.vehicle
        t_ms = frame_ms - int(round(self.pacing.latency_s * 1000.0))  # the oldest stamp that will do
        while vehicle.latest_setpoint_stamp_ms < t_ms and self.stop_reason is None:
            remaining = deadline - time.perf_counter()
            if remaining > 0:
                self.link.wait(remaining, self.pacing.spin_s)
                if self.stop_reason is not None:
                    return
            self.poll()
            if vehicle.latest_setpoint_stamp_ms >= t_ms:
                return
            if deadline - time.perf_counter() <= 0:
                self.missed_frames += 1
                log.log(logging.WARNING if self.missed_frames == 1 else logging.DEBUG,
                        "missed lockstep frame at t=%d ms (no setpoint within %.3g s)", frame_ms,
                        self.pacing.timeout_s)
                return

    def _pace_realtime(self, tick: int) -> None:
        target = self._wall_start + tick * self.tick_s
        while self.stop_reason is None:
            remaining = target - time.perf_counter()
            if remaining <= 0:
                return
            self.link.wait(remaining)
            self.poll()

    def _finished(self) -> bool:
        if self.plant.ditched:
            self.stop_reason = self.stop_reason or "ditched"
        duration = self.pacing.duration_s
        if duration is not None and self.plant.t >= duration - 1e-9:
            self.stop_reason = self.stop_reason or "duration"
        return self.stop_reason is not None

    def _report(self) -> None:
        now = time.perf_counter()
        if now - self._last_report < self.pacing.report_interval_s:
            return
        self._last_report = now
        wall = now - (self._wall_start or now)
        rate = self.plant.t / wall if wall > 0 else 0.0
        dropped = {k: v for k, v in self.vehicle.dropped.items() if v}
        log.info("t=%.1f s, %.1fx real time, mode %s, missed frames %d, dropped %s",
                 self.plant.t, rate, self.vehicle.mode_name, self.missed_frames, dropped or "none")

    # --- the flight ----------------------------------------------------------------------------------
    def run(self) -> Summary:
        pacing = self.pacing
        streams = self.vehicle.streams
        tick = 0
        try:
            while True:
                if self._reboots_due and self.plant.t >= self._reboots_due[0] - 1e-9 and tick > 0:
                    self._reboot()
                    streams = self.vehicle.streams
                self.poll()
                t_ms = self.now_ms()
                self.vehicle.bank_command(t_ms)
                sent_attitude = self.send_frame(streams.due(tick))
                if self._finished():
                    break
                if tick == 0 and (pacing.lockstep or pacing.wait_for_heartbeat):
                    self._wait_for_client()
                    if self.stop_reason is not None:
                        break
                if self._wall_start is None:
                    self._wall_start = time.perf_counter()
                    self._cpu_start = time.process_time()
                if pacing.lockstep and sent_attitude:
                    self._wait_for_setpoint(t_ms)
                    if self.stop_reason is not None:
                        break
                bank = self.vehicle.bank_command(t_ms)
                step = self.plant.step
                for _ in range(pacing.steps_per_tick):
                    step(bank)
                tick += 1
                if not pacing.lockstep:
                    self._pace_realtime(tick)
                if tick % 64 == 0:
                    self._report()
        finally:
            started = self._wall_start is not None
            wall = time.perf_counter() - self._wall_start if started else 0.0
            cpu = time.process_time() - self._cpu_start if started else 0.0
        return Summary(
            sim_time_s=self.plant.t, wall_time_s=wall, cpu_time_s=cpu, ditch_time_s=self.plant.ditch_time,
            frames_sent=self.frames_sent, messages_sent=self.link.messages_sent, missed_frames=self.missed_frames,
            setpoints_accepted=self.vehicle.setpoints_accepted + self._earlier["setpoints_accepted"],
            setpoints_outside_guided=self.vehicle.setpoints_outside_guided
            + self._earlier["setpoints_outside_guided"],
            guided_timeouts=self.vehicle.guided_timeouts + self._earlier["guided_timeouts"], reboots=self.reboots,
            dropped={k: self.vehicle.dropped[k] + self._earlier[k] for k in DROP_REASONS}, lockstep=pacing.lockstep,
            stopped_by=self.stop_reason or "end")
