"""The companion's wiring and main loop: telemetry in, controller on vehicle time, envelope, setpoint out.

``Companion`` owns one ``VehicleLink`` and the pure pieces (assembler, controller,
envelope). The controller is whatever ``companion.controllers.build_controller`` makes
(ESC1/ESC2 on their objective, or the soaring controller); the soaring controller's
adapted values go out as NAMED_VALUE_FLOAT once per cycle, so the tlog records them.
It runs on the vehicle's clock: the controller steps once per ATTITUDE, on
ATTITUDE.time_boot_ms, at the configured period until the rate is measured and on the
measured period after (``EscClock``, ``Companion._retime``), and every setpoint
carries the stamp of the ATTITUDE it answers. Only the heartbeat, command timeouts and
the link-loss failsafe use the wall clock, because they are about the link itself.
A vehicle reboot (its clock going back, confirmed by ``TelemetryAssembler``) is a new
start: the clock, filters and controller restart, streams and GUIDED are asked for
again, and the envelope's hand-over takes control from the bank the vehicle flies.
"""

from __future__ import annotations

import math
import signal
import statistics
import sys
import time
from collections import Counter, deque
from typing import Any, Callable, TextIO

from companion.controllers import ObjectiveESC, build_controller, needs_wind
from companion.link import LINK_REASONS, LinkError, VehicleLink, mavlink, mavutil
from companion.objective import total_energy
from companion.pitch import Lead, PitchSetpoint
from companion.signing import SIGNING_REASONS, wire_protocol
from companion.safety import Envelope, EnvelopeLimits
from companion.telemetry import Telemetry
from companion.telemetry_in import Frame, TelemetryAssembler

#: Every reason input is refused, in the order the summary lists them: the link's, the
#: signing layer's, and messages from a sender that is not the vehicle.
REJECT_REASONS = LINK_REASONS + SIGNING_REASONS + ("other_sender",)

#: A measured frame period within this fraction of the clock's is not re-timed on.
RETIME_TOLERANCE = 0.03

#: NAMED_VALUE_FLOAT names of the soaring controller's per-cycle record (<= 10 characters).
CYCLE_VALUES = {"cycle": "cycle", "zc": "zc", "shear_m": "shear", "J": "J"}


class EscClock:
    """The ESC's clock, slaved to the vehicle's stamps: one step per frame of the stream.

    Each frame advances the clock by ``n = round(gap / dt)`` steps, the last on the
    frame's own time: a frame on time is one step, a lost frame costs one extra step with
    the measurement held, a frame that comes early (``n = 0``) costs none (the last
    command is repeated). ``dt`` starts as the configured period and is re-timed on the
    measured one (``retime``), so a stream slower than asked (ArduPlane's 40 Hz for 50)
    does not turn every fifth frame into a catch-up step. A gap of more than
    ``max_catch_up`` steps (link loss, vehicle reboot) re-synchronises the clock on the
    frame instead of replaying the gap.
    """

    def __init__(self, dt: float, max_catch_up: int = 5) -> None:
        self.dt = dt
        self.max_catch_up = max_catch_up
        self.t: float | None = None
        self.resyncs = 0
        self.catch_up_steps = 0
        self.skipped_frames = 0
        self.gaps: deque[float] = deque(maxlen=100)  # the latest frame periods, for retiming

    def median_gap(self) -> float | None:
        """The median of the latest frame periods: the stream's own step (lost frames aside)."""
        return statistics.median(self.gaps) if self.gaps else None

    def resync(self) -> None:
        self.t = None

    def retime(self, dt: float) -> None:
        """Step on a measured frame period from now on."""
        self.dt = dt

    def advance(self, t: float) -> list[float]:
        if self.t is None:
            self.t = t
            return [t]
        gap = t - self.t
        if gap > (self.max_catch_up + 0.5) * self.dt:
            self.resyncs += 1
            self.t = t
            return [t]
        if gap > 0:
            self.gaps.append(gap)
        n = int(gap / self.dt + 0.5)
        if n <= 0:
            self.skipped_frames += 1
            return []
        start = self.t
        self.t = t
        self.catch_up_steps += n - 1
        return [start + gap * k / n for k in range(1, n)] + [t]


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
    def __init__(self, config: dict[str, Any], link: VehicleLink,
                 out: TextIO = sys.stdout, clock: Callable[[], float] = time.monotonic) -> None:
        self.config = config
        self.link = link
        self.out = out
        self.clock = clock
        tel = config["telemetry"]
        self.rate_hz = tel["rate_hz"]
        self.dt = 1.0 / self.rate_hz
        self.assembler = TelemetryAssembler(tel["max_age_s"], need_wind=needs_wind(config))
        self.controller = build_controller(config, self.dt, config["wind_rate"]["tau_s"])
        self.cycles_logged = 0  # rows of the controller's history logged so far
        # the CycleSummary of each history row not yet logged, by row position: caught
        # after the step that closed it, because controller.last_cycle only holds the newest
        self._cycle_summaries: dict[int, Any] = {}
        self.envelope = Envelope(EnvelopeLimits.from_config(config["envelope"]))
        self.pitch = PitchSetpoint.from_config(config["setpoint"]["pitch"])  # None: roll only
        lead = config["setpoint"]["pitch"]["lead_s"]
        self.pitch_lead = Lead(lead, config["setpoint"]["pitch"]["lead_tau_s"]) if self.pitch and lead > 0 else None
        self.pitch_range = [math.inf, -math.inf]
        self.esc_clock = EscClock(self.dt, tel["max_catch_up_steps"])
        self.rate = RateMonitor(tel["rate_window_s"])
        self.rate_slow = False
        self.retimes = 0
        self.stop_requested = False
        self.stop_reason = ""
        # flight record
        self.frames: Counter[str] = Counter()
        self.unhandled_at_stop = 0  # ATTITUDEs read (and logged) in the batch a stop interrupted
        self.setpoints = 0
        self.last_setpoint = 0.0
        self.last_esc_command = 0.0
        self.last_dither = 0.0
        self.last_J = math.nan
        self.last_sample: Telemetry | None = None
        self.t0: float | None = None
        self.flown_before_s = 0.0  # vehicle seconds flown before the last vehicle reboot
        self.reboots = 0
        self._takeover: str | None = "start-up" if self.envelope.limits.handover_at_start else None
        self._awaiting_sample = False  # after a reboot: nothing to hold until a sample was flown
        self.energy: list[float] = []  # e0, e_end, e_min, e_max kept as a running record
        self.setpoint_range = [math.inf, -math.inf]
        self.last_valid_wall: float | None = None
        self.next_status_t: float | None = None
        self.mode_seen: int | None = None
        self.wall_start = clock()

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
                self.mode_seen = msg.custom_mode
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
            stopped = self.envelope.holding_setpoints
            self.envelope.frame_received(frame.time_boot_ms / 1000.0, self.rate_hz)
            self._log_interventions()
            if stopped and not self.envelope.holding_setpoints and not self.envelope.link_lost:
                self._takeover = "link quality back"
        if frame.kind == "sample":
            assert frame.sample is not None
            self._fly(frame, frame.sample)
        elif not self.envelope.holding_setpoints and not self._awaiting_sample:
            self._send(frame.time_boot_ms, self.last_setpoint)  # hold: the ESC never sees it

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
        self._restart_filters()
        self.rate = RateMonitor(self.config["telemetry"]["rate_window_s"])
        self._takeover = "vehicle reboot"
        self._awaiting_sample = True
        self.link.stream_method = None
        self.link.request_streams(self.rate_hz, lambda method: self.log(
            f"streams at {self.rate_hz:g} Hz by {method}"))
        if guided:
            self.link.set_mode("GUIDED", lambda result: self.log(
                f"GUIDED requested: {'no COMMAND_ACK, sent SET_MODE' if result is None else f'ack result {result}'}"))

    def _send(self, time_boot_ms: int, bank_rad: float, sample: Telemetry | None = None) -> None:
        sample = sample or self.last_sample
        if self.pitch is not None and sample is not None:  # opt-in: hold CL by the pitch (companion/pitch.py)
            pitch = self.pitch.pitch(sample.V, sample.gamma, sample.phi)
            if self.pitch_lead is not None:
                pitch = min(self.pitch.max_rad, max(self.pitch.min_rad, self.pitch_lead(sample.t, pitch)))
            self.link.send_attitude_setpoint(time_boot_ms, bank_rad, pitch)
            self.pitch_range = [min(self.pitch_range[0], pitch), max(self.pitch_range[1], pitch)]
        else:
            self.link.send_bank_setpoint(time_boot_ms, bank_rad)
        self.setpoints += 1
        self.last_setpoint = bank_rad
        self.setpoint_range = [min(self.setpoint_range[0], bank_rad), max(self.setpoint_range[1], bank_rad)]

    def _fly(self, frame: Frame, sample: Telemetry) -> None:
        self.last_valid_wall = self.clock()
        self._awaiting_sample = False
        if self.envelope.link_lost:
            self.envelope.link_update(0.0, sample.t, self.last_valid_wall)
            self._restart_filters()
            self._takeover = "telemetry back"
        if self._takeover is not None:
            self.envelope.take_over(sample.phi, self._takeover)
            self._takeover = None
        if self.t0 is None:
            self.t0 = sample.t
            self.next_status_t = sample.t
        decision = None
        controller = self.controller
        for t_step in self.esc_clock.advance(sample.t):
            self.last_esc_command = float(controller.step(t_step, sample))
            self._note_cycle()
            self.last_J = controller.last_J
            self.last_dither = controller.dither
            decision = self.envelope(sample, self.last_esc_command, self.last_dither)
            if decision.phi_hat_hold is not None:
                controller.hold(decision.phi_hat_hold)
        if decision is None:  # early frame: same command, envelope still checked
            decision = self.envelope(sample, self.last_esc_command, self.last_dither)
            if decision.phi_hat_hold is not None:
                controller.hold(decision.phi_hat_hold)
        if not self.envelope.holding_setpoints:  # link_quality with action stop: the vehicle's timeout applies
            self._send(frame.time_boot_ms, decision.bank_setpoint_rad, sample)
        self._log_cycles(frame.time_boot_ms)
        self._log_interventions()
        self._record(sample)

    def _note_cycle(self) -> None:
        """After a step: if it closed a cycle (a new history row), keep that cycle's summary for its row."""
        history = getattr(self.controller, "history", None)
        if history and len(history) - 1 not in self._cycle_summaries and len(history) > self.cycles_logged:
            self._cycle_summaries[len(history) - 1] = self.controller.last_cycle

    def _log_cycles(self, time_boot_ms: int) -> None:
        """Each cycle the soaring controller closed: its record as NAMED_VALUE_FLOATs and one log line.

        Several cycles may close within one frame (catch-up steps); each line and each
        message carries its own history row and that cycle's own summary.
        """
        history = getattr(self.controller, "history", None)
        while history is not None and self.cycles_logged < len(history):
            row = history[self.cycles_logged]
            cycle = self._cycle_summaries.pop(self.cycles_logged, None)
            self.cycles_logged += 1
            for key, value in row.items():
                name = CYCLE_VALUES.get(key) or (f"a.{key[:-4]}" if key.endswith("_hat") else None)
                if name is not None:
                    self.link.send_named_value(time_boot_ms, name, value)
            adapted = " ".join(f"{k}={v:.3f}" for k, v in row.items() if k.endswith("_hat"))
            shape = "" if cycle is None else (
                f"period={cycle.period:.2f}s de={cycle.delta_e:+.2f}m z={cycle.z_min:.1f}..{cycle.z_max:.1f}m "
                f"V={cycle.V_min:.1f}..{cycle.V_max:.1f}m/s ")
            self.log(f"cycle {row['cycle']:.0f}: t={row['t']:.2f}s {shape}"
                     f"zc={row['zc']:.2f}m J={row.get('J', math.nan):.2f} {adapted}")

    def _restart_filters(self) -> None:
        if self.pitch_lead is not None:
            self.pitch_lead.reset()
        self.esc_clock.resync()
        self.controller.reset()
        self.envelope.restart_link_quality()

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
        duration = self.config["duration_s"]
        if duration is not None and self.flown_before_s + sample.t - self.t0 >= duration:
            self.request_stop(f"duration {duration:g} s reached")

    def _retime(self, rate: float) -> None:
        """Step, and discretise the ESC's filters, on the measured frame period (#11).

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
        self.esc_clock.retime(period)
        self.dt = period
        if isinstance(self.controller, ObjectiveESC):
            phi_hat = self.controller.esc.phi_hat
            self.controller = build_controller(self.config, period, self.config["wind_rate"]["tau_s"])
            self.controller.hold(phi_hat)
        self.retimes += 1
        self.log(f"ESC re-timed on the measured frame period {period * 1000:.1f} ms "
                 f"(median gap; stream at {rate:.1f} Hz)")

    def status_line(self, sample: Telemetry) -> str:
        rate = f"{self.rate.rate:.1f}Hz" if self.rate.rate is not None else "-"
        return (f"t={sample.t:.2f}s mode={self._mode_name(self.mode_seen)} envelope={self.envelope.status} "
                f"J={self.last_J:.4g} phi_sp={_deg(self.last_setpoint)} phi={_deg(sample.phi)} "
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
        if link_cfg["guided_at_start"]:
            self.link.set_mode("GUIDED", lambda result: self.log(
                f"GUIDED requested: {'no COMMAND_ACK, sent SET_MODE' if result is None else f'ack result {result}'}"))
        for msg in backlog:
            self.handle(msg)
        self._loop()
        self._leave(link_cfg["mode_at_exit"])
        self.log(self.summary())
        return 0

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
        done: list[int | None] = []
        self.link.set_mode(mode, done.append)
        cfg = self.config["link"]
        deadline = self.clock() + cfg["command_timeout_s"] * cfg["command_attempts"] + 0.2
        while not done and self.clock() < deadline:
            self.link.commands.tick()
            self.link.wait_readable(0.02)
            self.link.receive()
        self.log(f"mode {mode} requested at exit: "
                 f"{'no COMMAND_ACK' if not done or done[0] is None else f'ack result {done[0]}'}")

    def summary(self) -> str:
        t_end = self.last_sample.t if self.last_sample else 0.0
        flown = self.flown_before_s + (t_end - self.t0 if self.t0 is not None else 0.0)
        wall = self.clock() - self.wall_start
        guards = " ".join(f"{name}={count}/{seconds:.2f}s"
                          for name, (count, seconds) in self.envelope.summary(t_end, self.clock()).items())
        drops = f"{sum(self.assembler.drops.values())}" + "".join(
            f" dropped.{k}={v}" for k, v in sorted(self.assembler.drops.items()))
        e = self.energy or [math.nan] * 4
        lo, hi = self.setpoint_range if self.setpoints else (math.nan, math.nan)
        rate = f"{self.rate.rate:.1f}" if self.rate.rate is not None else "nan"
        return (f"companion summary: reason={self.stop_reason or 'end'} flown={flown:.2f}s wall={wall:.2f}s "
                f"frames={sum(self.frames.values())} samples={self.frames['sample']} setpoints={self.setpoints} "
                f"unhandled_at_stop={self.unhandled_at_stop} dropped={drops} malformed={self.link.malformed} "
                f"rejected={sum(self.link.rejected.values())} "
                + "".join(f"rejected.{r}={self.link.rejected[r]} " for r in REJECT_REASONS)
                + f"peer_changes={self.link.peer_changes} reboots={self.reboots} streams={self.link.stream_method} "
                f"rate={rate}Hz esc_resyncs={self.esc_clock.resyncs} catch_up_steps={self.esc_clock.catch_up_steps} "
                f"esc_retimes={self.retimes} "
                f"interventions: {guards} "
                f"e0={e[0]:.3f} e_end={e[1]:.3f} e_min={e[2]:.3f} e_max={e[3]:.3f} "
                f"phi_sp_range={_deg(lo)}..{_deg(hi)}"
                + (f" pitch_sp_range={_deg(self.pitch_range[0])}..{_deg(self.pitch_range[1])}"
                   if self.pitch is not None and self.setpoints else ""))
