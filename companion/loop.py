"""The closed loop from a measured frame to the setpoint: clock, controller, envelope, setpoint shaping.

One pure object for every flight: the companion over MAVLink (``companion.app``, its I/O
shell), the offline runner (``sitl.run.offline``) and the paper's reproduction
(``sitl.paper.simulate``) step the same ``ClosedLoop``, so an offline flight and one over
MAVLink differ by the MAVLink edge alone (its units and float32, ``tests/test_edge.py``).

Per frame (``fly``): the controller steps on the vehicle's clock (``EscClock``: one step per
frame, catch-up steps for lost frames, none for an early one), each command goes through the
envelope (which may hold the controller's estimate: the bumpless hand-back), and the
setpoint is shaped: the bank, and with ``setpoint.pitch`` the pitch that holds the CL
(``companion.pitch``, with its phase lead). A frame that cannot be flown (``hold``) repeats
the last setpoint. Wall-clock matters (the link-loss timer, the heartbeat) stay with the caller.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import dataclass
from typing import Any

from companion.controller import Command, Controller, Record
from companion.controllers import build_controller
from companion.pitch import Lead, LiftFeedback, PitchSetpoint, pitch_for_alpha
from companion.safety import Envelope, EnvelopeLimits
from companion.telemetry import Telemetry


class EscClock:
    """The controller's clock, slaved to the vehicle's stamps: one step per frame of the stream.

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


@dataclass(frozen=True)
class Setpoint:
    """What goes to the vehicle: ``bank`` (rad, the paper's sign) and ``pitch`` (rad, nose up; None: roll only)."""

    bank: Any
    pitch: float | None = None


class ClosedLoop:
    """Clock + controller + envelope (optional: the paper flies without one) + setpoint shaping."""

    def __init__(self, controller: Controller, envelope: Envelope | None, dt: float, max_catch_up: int = 5,
                 pitch: PitchSetpoint | None = None, pitch_lead: Lead | None = None,
                 lift: LiftFeedback | None = None) -> None:
        self.controller = controller
        self.envelope = envelope
        self.clock = EscClock(dt, max_catch_up)
        self.pitch = pitch
        self.pitch_lead = pitch_lead
        self.lift = lift
        #: whether the vehicle flies the setpoints (the app: it is in GUIDED); the lift feedback's
        #: integral holds otherwise
        self.in_control = True
        self.CL_target = math.nan  # the latest CL the pitch setpoint held
        self.command = Command(0.0)  # the controller's latest
        self.setpoint = Setpoint(0.0)  # the latest shaped and sent
        self.last_sample: Telemetry | None = None  # the latest sample flown
        self.records: list[Record] = []  # what the controller recorded, until the caller takes them
        self._takeover: str | None = "start-up" if envelope is not None and envelope.limits.handover_at_start else None

    @property
    def holding_setpoints(self) -> bool:
        return self.envelope is not None and self.envelope.holding_setpoints

    # -- events between frames ----------------------------------------------------------
    def frame_received(self, t: float, rate_hz: float) -> None:
        """A new frame at vehicle time ``t`` (flown or not): the envelope's link-quality window counts it."""
        if self.envelope is None:
            return
        stopped = self.envelope.holding_setpoints
        self.envelope.frame_received(t, rate_hz)
        if stopped and not self.envelope.holding_setpoints and not self.envelope.link_lost:
            self._takeover = "link quality back"

    def take_over(self, why: str) -> None:
        """At the next sample the envelope's hand-over starts from the bank the vehicle flies."""
        self._takeover = why

    def restart(self) -> None:
        """A gap (telemetry back after a loss, a vehicle reboot): the clock, the filters, the controller."""
        if self.pitch_lead is not None:
            self.pitch_lead.reset()
        if self.lift is not None:
            self.lift.reset()
        self.clock.resync()
        self.controller.reset()
        if self.envelope is not None:
            self.envelope.restart_link_quality()

    def forget_sample(self) -> None:
        """A new time base (a vehicle reboot): nothing flown yet to shape a held setpoint from."""
        self.last_sample = None

    def retime(self, dt: float) -> None:
        """Step the clock and the controller on a measured frame period."""
        self.clock.retime(dt)
        self.controller.retime(dt)

    # -- frames ---------------------------------------------------------------------------
    def fly(self, sample: Telemetry) -> Setpoint | None:
        """The setpoint for a measured frame; None while the envelope holds setpoints back."""
        envelope, controller = self.envelope, self.controller
        if self._takeover is not None and envelope is not None:
            envelope.take_over(sample.phi, self._takeover)
        self._takeover = None
        bank = None
        for t_step in self.clock.advance(sample.t):
            self.command = command = controller.step(t_step, sample)
            self.records.extend(controller.take_records())
            bank = self._guard(sample, command)
        if bank is None:  # an early frame: the same command, the envelope still checked
            bank = self._guard(sample, self.command)
        self.last_sample = sample
        if self.holding_setpoints:  # nothing goes out: the vehicle's own setpoint timeout applies
            return None
        self.setpoint = self._shape(bank, sample, feedback=True)
        return self.setpoint

    def hold(self) -> Setpoint:
        """A frame that cannot be flown: the last setpoint again (its pitch from the last sample)."""
        self.setpoint = self._shape(self.setpoint.bank, self.last_sample)
        return self.setpoint

    def close(self) -> None:
        """The flight is over: the controller lets go of what it holds."""
        self.controller.close()

    def take_records(self) -> list[Record]:
        out, self.records = self.records, []
        return out

    def _guard(self, sample: Telemetry, command: Command) -> Any:
        if self.envelope is None:
            return command.bank
        decision = self.envelope(sample, command.bank, command.dither)
        if decision.phi_hat_hold is not None:
            self.controller.hold(decision.phi_hat_hold)
        return decision.bank_setpoint_rad

    def _shape(self, bank: Any, sample: Telemetry | None, feedback: bool = False) -> Setpoint:
        """The setpoint for ``bank``; ``feedback``: a new sample, the lift feedback steps on it."""
        command = self.command
        if command.pitch is not None:
            return Setpoint(bank, command.pitch)
        if self.pitch is None or sample is None:
            return Setpoint(bank)
        ps = self.pitch
        CL = ps.CL_target(sample.V) if command.CL is None else command.CL
        self.CL_target = CL
        alpha = ps.alpha_target(sample.V, CL)
        if self.lift is not None:
            if feedback:
                last = self.setpoint.pitch
                clipped = 0 if last is None else (1 if last >= ps.max_rad - 1e-9 else -1 if last <= ps.min_rad + 1e-9 else 0)
                self.lift.update(sample.t, sample.V, sample.accel_x, sample.accel_z, alpha + self.lift.correction,
                                 CL, active=self.in_control, clipped=clipped)
            alpha += self.lift.correction
        pitch = max(ps.min_rad, min(ps.max_rad, pitch_for_alpha(sample.gamma, alpha, sample.phi)))
        if self.pitch_lead is not None:
            pitch = min(ps.max_rad, max(ps.min_rad, self.pitch_lead(sample.t, pitch)))
        return Setpoint(bank, pitch)


def loop_from_config(config: dict[str, Any], controller: Controller | None = None) -> ClosedLoop:
    """The closed loop a validated companion config describes (its controller built unless given)."""
    dt = 1.0 / config["telemetry"]["rate_hz"]
    if controller is None:
        controller = build_controller(config, dt, config["wind_rate"]["tau_s"])
    pitch_cfg = config["setpoint"]["pitch"]
    pitch = PitchSetpoint.from_config(pitch_cfg)  # None: roll only
    lead = Lead(pitch_cfg["lead_s"], pitch_cfg["lead_tau_s"]) if pitch is not None and pitch_cfg["lead_s"] > 0 else None
    lift = LiftFeedback(pitch_cfg["feedback"]) if pitch is not None and pitch_cfg["feedback"]["enabled"] else None
    return ClosedLoop(controller, Envelope(EnvelopeLimits.from_config(config["envelope"])), dt,
                      config["telemetry"]["max_catch_up_steps"], pitch, lead, lift)
