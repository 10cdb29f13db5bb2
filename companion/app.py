"""The companion's I/O shell: telemetry in, the closed loop on vehicle time, setpoint out, the summary.

``Companion`` owns one ``VehicleLink``, the telemetry assembler and the closed loop
(``companion.loop.ClosedLoop``: clock, controller, envelope, setpoint shaping), the same
loop the offline runs fly. The controller is whatever ``companion.controllers.build_controller``
makes; its records (``companion.controller.Record``, a closed soaring cycle, ...) go out as
NAMED_VALUE_FLOAT, so the tlog holds them, and into the log. It runs on the vehicle's
clock: the controller steps once per ATTITUDE, on ATTITUDE.time_boot_ms, at the configured
period until the rate is measured and on the measured period after (``Companion._retime``),
and every setpoint carries the stamp of the ATTITUDE it answers. At the end it prints a
summary line for people and writes the same as JSON (``log.summary``) for programs. Only the heartbeat, command timeouts and
the link-loss failsafe use the wall clock, because they are about the link itself.
A vehicle reboot (its clock going back, confirmed by ``TelemetryAssembler``) is a new
start: the clock, filters and controller restart, streams and GUIDED are asked for
again, and the envelope's hand-over takes control from the bank the vehicle flies.
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any, Callable, TextIO

from companion.controller import Controller, json_safe
from companion.controllers import needs_wind
from companion.link import LINK_REASONS, LinkError, VehicleLink, mavlink, mavutil
from companion.loop import EscClock, Setpoint, loop_from_config
from companion.objective import total_energy
from companion.signing import SIGNING_REASONS, wire_protocol
from companion.telemetry import Telemetry
from companion.telemetry_in import Frame, TelemetryAssembler

#: Every reason input is refused, in the order the summary lists them: the link's, the
#: signing layer's, and messages from a sender that is not the vehicle.
REJECT_REASONS = LINK_REASONS + SIGNING_REASONS + ("other_sender",)

#: How often the lift feedback's target, measured CL and correction go out as NAMED_VALUE_FLOAT (Hz).
LIFT_RECORD_HZ = 5.0

#: A measured frame period within this fraction of the clock's is not re-timed on.
RETIME_TOLERANCE = 0.03

class RateMonitor:
    """Frames per second of vehicle time, measured over windows of ``window_s``."""

    def __init__(self, window_s: float) -> None:
        self.window_s = window_s
        self.start: float | None = None
        self.count = 0
        self.rate: float | None = None

    def frame(self, t: float) -> float | None:
        """Count a frame; returns the rate when a window closes."""
        if self.start is None:
            self.start = t
            return None
        self.count += 1
        if t - self.start >= self.window_s:
            self.rate = self.count / (t - self.start)
            self.start, self.count = t, 0
            return self.rate
        return None


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):+.1f}deg"


class Companion:
    def __init__(self, config: dict[str, Any], link: VehicleLink, out: TextIO = sys.stdout,
                 clock: Callable[[], float] = time.monotonic, controller: Controller | None = None) -> None:
        """``controller``: fly this one instead of the config's (any ``companion.controller.Controller``)."""
        self.config = config
        self.link = link
        self.out = out
        self.clock = clock
        tel = config["telemetry"]
        self.rate_hz = tel["rate_hz"]
        self.dt = 1.0 / self.rate_hz
        self.assembler = TelemetryAssembler(tel["max_age_s"], need_wind=needs_wind(config))
        self.loop = loop_from_config(config, controller)
        if self.loop.lift is not None:  # the lift feedback reads the accelerometer
            link.extra_streams = ("SCALED_IMU",)
        self._lift_every = max(1, round(self.rate_hz / LIFT_RECORD_HZ))
        self._lift_count = 0
        self.controller = self.loop.controller
        self.envelope = self.loop.envelope
        self.esc_clock: EscClock = self.loop.clock
        self.pitch_range = [math.inf, -math.inf]
        self.rate = RateMonitor(tel["rate_window_s"])
        self.rate_slow = False
        self.retimes = 0
        self.stop_requested = False
        self.stop_reason = ""
        # flight record
        self.frames: Counter[str] = Counter()
        self.records: Counter[str] = Counter()  # the controller's records, by kind
        self.record_log: list[dict[str, Any]] = []  # and each one (JSON), the first RECORD_LOG_MAX
        self.unhandled_at_stop = 0  # ATTITUDEs read (and logged) in the batch a stop interrupted
        self.setpoints = 0
        self.last_setpoint = 0.0
        self.last_sample: Telemetry | None = None
        self.t0: float | None = None
        self.flown_before_s = 0.0  # vehicle seconds flown before the last vehicle reboot
        self.reboots = 0
        self._awaiting_sample = False  # after a reboot: nothing to hold until a sample was flown
        self.energy: list[float] = []  # e0, e_end, e_min, e_max kept as a running record
        self.setpoint_range = [math.inf, -math.inf]
        self.last_valid_wall: float | None = None
        self.next_status_t: float | None = None
        self.mode_seen: int | None = None
        # the hand-over from the vehicle's own flight (link.guided_below_m): GUIDED is asked for once
        # the vehicle is low enough, and the flight's duration counts from when it is in GUIDED
        self.waiting_for_height = config["link"]["guided_at_start"] and config["link"]["guided_below_m"] is not None
        self.guided_requested = False
        self.guided_accepted = False
        self.left_guided = False  # the vehicle left GUIDED during the companion's flight
        self.control_t0: float | None = None  # vehicle time the companion's flight began (GUIDED)
        self.control_z0: float | None = None
        self.exit_mode: dict[str, Any] | None = None  # what link.mode_at_exit asked for, and the ack's result
        self.wall_start = clock()
        self.cpu_at_first_sample: float | None = None  # this process's CPU seconds then (the flight's own from there)

    # -- logging -------------------------------------------------------------------------
    def log(self, line: str) -> None:
        print(line, file=self.out, flush=True)

    def _log_interventions(self) -> None:
        for event in self.envelope.take_interventions():
            verb = "engaged" if event.engaged else "released"
            self.log(f"envelope: {event.guard} {verb} at t={event.t:.2f}s: {event.reason}")

    def _mode_name(self, number: int | None) -> str:
        if number is None:
            return "?"
        mapping = mavutil.mode_mapping_bynumber(self.link.vehicle_type or mavlink.MAV_TYPE_FIXED_WING) or {}
        return mapping.get(number, str(number))

    # -- telemetry -----------------------------------------------------------------------
    def handle(self, msg: Any) -> None:
        if msg.get_srcSystem() != self.link.target_system or msg.get_srcComponent() != self.link.target_component:
            self.link.rejected["other_sender"] += 1
            return
        if msg.get_type() == "HEARTBEAT":
            if msg.custom_mode != self.mode_seen:
                self.log(f"vehicle mode {self._mode_name(msg.custom_mode)}")
                was_guided = self._mode_name(self.mode_seen) == "GUIDED"
                self.mode_seen = msg.custom_mode
                now_guided = self._mode_name(msg.custom_mode) == "GUIDED"
                if was_guided and not now_guided and self.control_t0 is not None:
                    self.left_guided = True  # a pilot, a ground station, a watchdog on the autopilot
                elif now_guided and self.left_guided:
                    self.left_guided = False
                    self._entered_guided()
            return
        frame = self.assembler.on_message(msg)
        if frame is not None:
            self.on_frame(frame)

    def on_frame(self, frame: Frame) -> None:
        self.frames[frame.kind] += 1
        if frame.kind in ("out_of_order", "rejected"):
            return  # an old frame, or an ATTITUDE that cannot be trusted: never answered
        if frame.restarted:
            self._vehicle_rebooted(frame.time_boot_ms)
        if frame.kind in ("sample", "dropped"):  # a new frame: the link-quality window counts it
            self.loop.frame_received(frame.time_boot_ms / 1000.0, self.rate_hz)
            self._log_interventions()
        if frame.kind == "sample":
            assert frame.sample is not None
            self._fly(frame, frame.sample)
        elif not self.envelope.holding_setpoints and not self._awaiting_sample:
            self._send(frame.time_boot_ms, self.loop.hold())  # hold: the controller never sees it

    def _vehicle_rebooted(self, time_boot_ms: int) -> None:
        """The vehicle's clock went back: a new time base, a vehicle that forgot our requests."""
        self.reboots += 1
        guided = self.config["link"]["guided_at_start"]
        self.log(f"vehicle clock went back to t={time_boot_ms / 1000:.2f}s: vehicle rebooted; "
                 f"re-synchronising, asking for streams{' and GUIDED' if guided else ''} again")
        if self.last_sample is not None and self.t0 is not None:
            self.flown_before_s += self.last_sample.t - self.t0
        self.t0 = None
        self.last_sample = None
        self.loop.forget_sample()
        self.loop.restart()
        self.rate = RateMonitor(self.config["telemetry"]["rate_window_s"])
        self.loop.take_over("vehicle reboot")
        self._awaiting_sample = True
        self.link.stream_method = None
        self.link.request_streams(self.rate_hz, lambda method: self.log(
            f"streams at {self.rate_hz:g} Hz by {method}"))
        if guided:
            self.link.set_mode("GUIDED", lambda result: self.log(
                f"GUIDED requested: {'no COMMAND_ACK, sent SET_MODE' if result is None else f'ack result {result}'}"))

    def _send(self, time_boot_ms: int, setpoint: Setpoint) -> None:
        if setpoint.pitch is not None:  # opt-in: hold CL by the pitch (companion/pitch.py), or the controller's
            self.link.send_attitude_setpoint(time_boot_ms, setpoint.bank, setpoint.pitch)
            self.pitch_range = [min(self.pitch_range[0], setpoint.pitch), max(self.pitch_range[1], setpoint.pitch)]
        else:
            self.link.send_bank_setpoint(time_boot_ms, setpoint.bank)
        self.setpoints += 1
        self.last_setpoint = setpoint.bank
        self.setpoint_range = [min(self.setpoint_range[0], setpoint.bank), max(self.setpoint_range[1], setpoint.bank)]

    def _fly(self, frame: Frame, sample: Telemetry) -> None:
        self.last_valid_wall = self.clock()
        self._awaiting_sample = False
        if self.envelope.link_lost:
            self.envelope.link_update(0.0, sample.t, self.last_valid_wall)
            self.loop.restart()
            self.loop.take_over("telemetry back")
        if self.t0 is None:
            self.t0 = sample.t
            self.next_status_t = sample.t
            self.cpu_at_first_sample = time.process_time()
        self.loop.in_control = self._mode_name(self.mode_seen) == "GUIDED" and not self.waiting_for_height
        setpoint = self.loop.fly(sample)
        # the link-loss timer runs from the sample's answer: a controller that waited for its planner
        # (lockstep) held this frame, and the vehicle, meanwhile; the link was not silent
        self.last_valid_wall = self.clock()
        if setpoint is not None:  # None: link_quality with action stop, the vehicle's timeout applies
            self._send(frame.time_boot_ms, setpoint)
            self._record_lift(frame.time_boot_ms)
        self._log_records(frame.time_boot_ms)
        self._log_interventions()
        self._record(sample)

    def _record_lift(self, time_boot_ms: int) -> None:
        """The lift feedback at LIFT_RECORD_HZ as NAMED_VALUE_FLOAT (the tlog holds target, measured, correction)."""
        lift = self.loop.lift
        if lift is None:
            return
        self._lift_count += 1
        if self._lift_count % self._lift_every:
            return
        self.link.send_named_value(time_boot_ms, "CL_target", self.loop.CL_target)
        self.link.send_named_value(time_boot_ms, "CL_meas", lift.CL_filtered)
        self.link.send_named_value(time_boot_ms, "CL_dalpha", math.degrees(lift.correction))

    def _log_records(self, time_boot_ms: int) -> None:
        """What the controller recorded this frame: one NAMED_VALUE_FLOAT per value, one log line each."""
        for record in self.loop.take_records():
            self.records[record.kind] += 1
            if len(self.record_log) < RECORD_LOG_MAX:
                self.record_log.append(record.as_dict())
            for name, value in record.values.items():
                self.link.send_named_value(time_boot_ms, name, value)
            if record.text:
                self.log(record.text)

    def _record(self, sample: Telemetry) -> None:
        self.last_sample = sample
        e = float(total_energy(sample.V, sample.z))
        if not self.energy:
            self.energy = [e, e, e, e]
        self.energy[1] = e
        self.energy[2] = min(self.energy[2], e)
        self.energy[3] = max(self.energy[3], e)
        if self.link.stream_method is not None:
            rate = self.rate.frame(sample.t)
            if rate is not None:
                self._retime(rate)
                slow = rate < self.config["telemetry"]["rate_warn_fraction"] * self.rate_hz
                if slow and not self.rate_slow:
                    self.log(f"warning: telemetry at {rate:.1f} Hz, asked {self.rate_hz:g} Hz")
                elif self.rate_slow and not slow:
                    self.log(f"telemetry rate back to {rate:.1f} Hz")
                self.rate_slow = slow
        assert self.next_status_t is not None and self.t0 is not None
        if sample.t >= self.next_status_t:
            self.next_status_t += self.config["log"]["status_period_s"]
            self.log(self.status_line(sample))
        if self.waiting_for_height:
            self._take_guided_when_low(sample)
        duration = self.config["duration_s"]
        if self.control_t0 is None and not self.waiting_for_height:
            self.control_t0, self.control_z0 = self.t0, sample.z
        if duration is not None and self.control_t0 is not None and not self.waiting_for_height \
                and self.flown_before_s + sample.t - self.control_t0 >= duration:
            self.request_stop(f"duration {duration:g} s reached")

    def _take_guided_when_low(self, sample: Telemetry) -> None:
        """The hand-over from the vehicle's own flight: GUIDED once the height is at or below guided_below_m."""
        below = self.config["link"]["guided_below_m"]
        if not self.guided_requested and self._mode_name(self.mode_seen) == "GUIDED":
            self.guided_requested = True  # somebody engaged GUIDED already (a restart, a watchdog, a pilot)
            self.log(f"hand-over: the vehicle is in GUIDED already at z={sample.z:.2f}m: the companion flies")
        if not self.guided_requested and sample.z <= below:
            self.guided_requested = True
            self.log(f"hand-over: z={sample.z:.2f}m at or below {below:g} m in mode "
                     f"{self._mode_name(self.mode_seen)} at t={sample.t:.2f}s: requesting GUIDED")
            self.link.set_mode("GUIDED", self._guided_answer)
        if self.guided_requested and (self.guided_accepted or self._mode_name(self.mode_seen) == "GUIDED"):
            self.waiting_for_height = False
            self.control_t0, self.control_z0 = sample.t, sample.z
            self.loop.take_over("hand-over from the vehicle's own flight")
            self.log(f"hand-over: the companion flies from t={sample.t:.2f}s, z={sample.z:.2f}m, V={sample.V:.2f}m/s")

    def _guided_answer(self, result: int | None) -> None:
        self.log(f"GUIDED requested: {'no COMMAND_ACK, sent SET_MODE' if result is None else f'ack result {result}'}")
        if result == mavlink.MAV_RESULT_ACCEPTED:
            self.guided_accepted = True  # the HEARTBEAT that says so comes within a second

    def _entered_guided(self) -> None:
        """The vehicle came back into GUIDED during the flight (a pilot, a watchdog on the autopilot):
        the envelope's hand-over slews from the bank it flies."""
        if self.last_sample is not None:
            self.loop.take_over("vehicle entered GUIDED")

    def _retime(self, rate: float) -> None:
        """Step, and discretise the controller's filters, on the measured frame period (#11).

        The ESC1/ESC2 filters and the Wdot differentiator are discretised at a fixed dt.
        The period stepped on is the median frame gap, not 1/rate: ArduPlane with a 50 Hz
        loop sends a "40 Hz" stream on its 20 ms ticks (gaps 20, 20, 20, 40 ms), which is a
        50 Hz grid with every fourth frame missing, and is stepped right at 20 ms (the
        40 ms gap is two steps). A steady stream slower than asked (a median gap of 25 ms)
        gets its filters discretised again, once, on its period, instead of being stepped
        with a dt they were not made for; phi_hat carries over. A change under
        RETIME_TOLERANCE (measurement jitter) is ignored.
        """
        period = self.esc_clock.median_gap() or 1.0 / rate
        if abs(period - self.esc_clock.dt) <= RETIME_TOLERANCE * self.esc_clock.dt:
            return
        self.loop.retime(period)
        self.dt = period
        self.retimes += 1
        self.log(f"ESC re-timed on the measured frame period {period * 1000:.1f} ms "
                 f"(median gap; stream at {rate:.1f} Hz)")

    def status_line(self, sample: Telemetry) -> str:
        rate = f"{self.rate.rate:.1f}Hz" if self.rate.rate is not None else "-"
        J = self.controller.components.get("J", math.nan)
        return (f"t={sample.t:.2f}s mode={self._mode_name(self.mode_seen)} envelope={self.envelope.status} "
                f"J={J:.4g} phi_sp={_deg(self.last_setpoint)} phi={_deg(sample.phi)} "
                f"z={sample.z:.2f}m V={sample.V:.2f}m/s e={self.energy[1]:.2f}m rate={rate}")

    # -- lifecycle ----------------------------------------------------------------------
    def request_stop(self, reason: str) -> None:
        if not self.stop_requested:
            self.stop_requested = True
            self.stop_reason = reason

    def install_signal_handlers(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda signum, _frame: self.request_stop(signal.Signals(signum).name))

    def run(self) -> int:
        link_cfg = self.config["link"]
        try:
            hb, backlog = self.link.wait_vehicle(link_cfg["heartbeat_timeout_s"], lambda: self.stop_requested)
        except LinkError as err:
            if self.stop_requested:
                self.log(f"companion summary: stopped ({self.stop_reason}) before a vehicle was seen")
                self._write_summary({"version": SUMMARY_VERSION, "vehicle_seen": False, "reason": self.stop_reason})
                return 0
            print(f"companion: error: {err}", file=sys.stderr, flush=True)
            return 1
        self.mode_seen = hb.custom_mode
        self.log(f"vehicle sysid={self.link.target_system} compid={self.link.target_component} "
                 f"type={hb.type} mode={self._mode_name(hb.custom_mode)}; companion "
                 f"{self.link.conn.mav.srcSystem}/{self.link.conn.mav.srcComponent}, "
                 f"MAVLink {wire_protocol(self.link.conn)}")
        self.link.request_streams(self.rate_hz, lambda method: self.log(
            f"streams at {self.rate_hz:g} Hz by {method}"))
        if self.waiting_for_height:
            self.log(f"hand-over: the vehicle flies {self._mode_name(hb.custom_mode)} until it is at or below "
                     f"{link_cfg['guided_below_m']:g} m")
        elif link_cfg["guided_at_start"]:
            self.link.set_mode("GUIDED", lambda result: self.log(
                f"GUIDED requested: {'no COMMAND_ACK, sent SET_MODE' if result is None else f'ack result {result}'}"))
        for msg in backlog:
            self.handle(msg)
        try:
            self._loop()
        finally:
            self.loop.close()
        self._leave(link_cfg["mode_at_exit"])
        data = self.summary_data()
        self.log(self.summary(data))
        self._write_summary(data)
        return 0

    def _write_summary(self, data: dict[str, Any]) -> None:
        path = self.config["log"]["summary"]
        if path:
            try:
                write_summary(path, data)
            except OSError as err:
                print(f"companion: error: log.summary: cannot write {path}: {err.strerror}", file=sys.stderr, flush=True)

    def _loop(self) -> None:
        next_heartbeat = self.clock()
        while not self.stop_requested:
            now = self.clock()
            if now >= next_heartbeat:
                self.link.send_heartbeat()
                next_heartbeat = now + 1.0
            self.link.commands.tick()
            if self.last_valid_wall is not None and not self.envelope.link_lost:
                t = self.last_sample.t if self.last_sample else 0.0
                if self.envelope.link_update(now - self.last_valid_wall, t, now):
                    self._log_interventions()
            self.link.wait_readable(min(0.05, max(0.0, next_heartbeat - self.clock())))
            batch = self.link.receive()
            for i, msg in enumerate(batch):
                self.handle(msg)
                if self.stop_requested:
                    self.unhandled_at_stop += sum(m.get_type() == "ATTITUDE" for m in batch[i + 1:])
                    break

    def _leave(self, mode: str | None) -> None:
        if not mode:
            return
        self.exit_mode = {"mode": mode, "result": None}
        done: list[int | None] = []
        self.link.set_mode(mode, done.append)
        cfg = self.config["link"]
        deadline = self.clock() + cfg["command_timeout_s"] * cfg["command_attempts"] + 0.2
        while not done and self.clock() < deadline:
            self.link.commands.tick()
            self.link.wait_readable(0.02)
            self.link.receive()
        self.exit_mode["result"] = done[0] if done else None
        self.log(f"mode {mode} requested at exit: "
                 f"{'no COMMAND_ACK' if not done or done[0] is None else f'ack result {done[0]}'}")

    def summary_data(self) -> dict[str, Any]:
        """The flight's summary as data (what ``log.summary`` holds as JSON; NaN as null)."""
        t_end = self.last_sample.t if self.last_sample else 0.0
        flown = self.flown_before_s + (t_end - self.t0 if self.t0 is not None else 0.0)
        e = self.energy or [math.nan] * 4
        lo, hi = self.setpoint_range if self.setpoints else (math.nan, math.nan)
        pitched = self.pitch_range[0] <= self.pitch_range[1]
        return json_safe({
            "version": SUMMARY_VERSION, "vehicle_seen": True, "reason": self.stop_reason or "end",
            "controller": self.controller.kind, "flown_s": flown, "wall_s": self.clock() - self.wall_start,
            "frames": sum(self.frames.values()), "samples": self.frames["sample"], "setpoints": self.setpoints,
            "unhandled_at_stop": self.unhandled_at_stop,
            "dropped": {"total": sum(self.assembler.drops.values()), "by_reason": dict(sorted(self.assembler.drops.items()))},
            "malformed": self.link.malformed, "received": self.link.received, "unused": self.link.unused,
            "rejected": {"total": sum(self.link.rejected.values()),
                         "by_reason": {r: self.link.rejected[r] for r in REJECT_REASONS}},
            "peer_changes": self.link.peer_changes, "reboots": self.reboots, "streams": self.link.stream_method,
            "rate_hz": self.rate.rate, "esc_resyncs": self.esc_clock.resyncs,
            "catch_up_steps": self.esc_clock.catch_up_steps, "esc_retimes": self.retimes,
            "interventions": {name: {"count": count, "seconds": seconds} for name, (count, seconds)
                              in self.envelope.summary(t_end, self.clock()).items()},
            "energy": {"e0": e[0], "e_end": e[1], "e_min": e[2], "e_max": e[3]},
            "bank_setpoint_range_rad": [lo, hi],
            "pitch_setpoint_range_rad": list(self.pitch_range) if pitched else None,
            "records": dict(self.records),
            "record_log": self.record_log,
            "controller_summary": dict(self.controller.summary()),
            "first_sample_s": self.t0, "control_from_s": self.control_t0, "control_from_z_m": self.control_z0,
            "mode_at_exit": self.exit_mode,
            "cpu_s": (time.process_time() - self.cpu_at_first_sample) if self.cpu_at_first_sample is not None else None,
        })

    def summary(self, data: dict[str, Any] | None = None) -> str:
        """The summary line for people (``companion summary: ...``), from ``summary_data``."""
        d = data or self.summary_data()

        def num(value: Any, fmt: str) -> str:
            return format(value if value is not None else math.nan, fmt)

        guards = " ".join(f"{name}={g['count']}/{g['seconds']:.2f}s" for name, g in d["interventions"].items())
        drops = f"{d['dropped']['total']}" + "".join(f" dropped.{k}={v}" for k, v in d["dropped"]["by_reason"].items())
        e = d["energy"]
        lo, hi = d["bank_setpoint_range_rad"]
        pitch = d["pitch_setpoint_range_rad"]
        rate = num(d["rate_hz"], ".1f")
        return (f"companion summary: reason={d['reason']} flown={d['flown_s']:.2f}s wall={d['wall_s']:.2f}s "
                f"frames={d['frames']} samples={d['samples']} setpoints={d['setpoints']} "
                f"unhandled_at_stop={d['unhandled_at_stop']} dropped={drops} malformed={d['malformed']} "
                f"received={d.get('received')} unused={d.get('unused')} "
                f"rejected={d['rejected']['total']} "
                + "".join(f"rejected.{r}={n} " for r, n in d["rejected"]["by_reason"].items())
                + f"peer_changes={d['peer_changes']} reboots={d['reboots']} streams={d['streams']} "
                f"rate={rate}Hz esc_resyncs={d['esc_resyncs']} catch_up_steps={d['catch_up_steps']} "
                f"esc_retimes={d['esc_retimes']} "
                f"interventions: {guards} "
                f"e0={num(e['e0'], '.3f')} e_end={num(e['e_end'], '.3f')} e_min={num(e['e_min'], '.3f')} "
                f"e_max={num(e['e_max'], '.3f')} "
                f"phi_sp_range={_deg(num_or_nan(lo))}..{_deg(num_or_nan(hi))}"
                + (f" pitch_sp_range={_deg(pitch[0])}..{_deg(pitch[1])}" if pitch is not None and d["setpoints"] else ""))


SUMMARY_VERSION = 1

#: How many of the controller's records the summary keeps whole (a 600 s soaring flight makes ~100).
RECORD_LOG_MAX = 2000


def num_or_nan(value: Any) -> float:
    return math.nan if value is None else value


def write_summary(path: str | Path, data: dict[str, Any]) -> None:
    """The summary as one JSON file, replaced whole (a reader never sees half of it)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, path)
