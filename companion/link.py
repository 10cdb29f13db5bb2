"""The companion's MAVLink link: connection, heartbeats, commands, stream requests, setpoints, tlog.

A thin shell over one pymavlink connection (MAVLink 2, ardupilotmega dialect). It knows
nothing about the ESC: it delivers received messages, sends what it is told, writes
every packet of both directions to the tlog, and keeps the bookkeeping of the link
(input refused and why, the stream-request method that worked, command acknowledgements).

On UDP it reads datagram by datagram (a broken one cannot swallow the next; one that does
not start with a MAVLink magic byte is refused whole, without running the parser over
it), a bounded number per call (a flood cannot starve heartbeats and timers), and once the vehicle is
found a datagram of whole, valid, unsigned frames from it is read from the frames' headers
(``companion.frames``): only the messages the companion uses are decoded, the rest go to the
tlog and are counted (``unused``); anything else goes through pymavlink's parser as before,
which counts what it refuses. Once the vehicle is found it listens to the vehicle's address only: pymavlink's ``udpin`` would otherwise
take every sender as a client and send the setpoints to all of them. A vehicle that
reappears at a new address (a restarted MAVProxy) is followed once the old address has
been silent for ``peer_timeout_s`` and the new one sends the vehicle's HEARTBEAT.
"""

from __future__ import annotations

import errno
import os
import select
import socket
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any, Callable

os.environ.setdefault("MAVLINK20", "1")  # before pymavlink picks its wire protocol
from pymavlink import mavutil  # noqa: E402

if mavutil.mavlink.WIRE_PROTOCOL_VERSION != "2.0":  # pymavlink was imported earlier in v1
    os.environ["MAVLINK20"] = "1"
    mavutil.set_dialect("ardupilotmega")

from companion.frames import FrameReader  # noqa: E402
from companion.telemetry import roll_from_bank, roll_pitch_quaternion, roll_quaternion  # noqa: E402
from companion.tlog import TlogWriter  # noqa: E402

mavlink = mavutil.mavlink

#: SET_ATTITUDE_TARGET type_mask: ArduPlane reads roll from the quaternion, pitch and
#: throttle stay with the vehicle (DESIGN.md; 0b11000110).
ROLL_ONLY_TYPE_MASK = 0b11000110
#: The opt-in roll-and-pitch setpoint (``setpoint.pitch``, companion/pitch.py): ArduPlane
#: reads roll and pitch from the quaternion, yaw and throttle stay with it (0b11000100).
ROLL_PITCH_TYPE_MASK = 0b11000100

#: What the companion needs (and NAV_CONTROLLER_OUTPUT for the log: command vs response).
STREAMED_MESSAGES = {
    "ATTITUDE": mavlink.MAVLINK_MSG_ID_ATTITUDE,
    "GLOBAL_POSITION_INT": mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
    "VFR_HUD": mavlink.MAVLINK_MSG_ID_VFR_HUD,
    "WIND": mavlink.MAVLINK_MSG_ID_WIND,
    "NAV_CONTROLLER_OUTPUT": mavlink.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT,
}

#: Streamed only when asked for (``VehicleLink.extra_streams``): the accelerometer for the lift
#: feedback of the pitch setpoint (``setpoint.pitch.feedback``), with its legacy stream.
OPTIONAL_STREAMS = {"SCALED_IMU": (mavlink.MAVLINK_MSG_ID_SCALED_IMU, mavlink.MAV_DATA_STREAM_RAW_SENSORS)}

#: The legacy streams that carry those messages on ArduPilot.
LEGACY_STREAMS = (
    mavlink.MAV_DATA_STREAM_EXTRA1,  # ATTITUDE
    mavlink.MAV_DATA_STREAM_EXTRA2,  # VFR_HUD
    mavlink.MAV_DATA_STREAM_EXTRA3,  # WIND
    mavlink.MAV_DATA_STREAM_POSITION,  # GLOBAL_POSITION_INT
    mavlink.MAV_DATA_STREAM_EXTENDED_STATUS,  # NAV_CONTROLLER_OUTPUT
)

#: Why input is refused before it reaches the companion (``VehicleLink.rejected``); the
#: signing layer adds ``companion.signing.SIGNING_REASONS``. ``malformed`` = the first four.
MALFORMED_REASONS = ("bad_prefix", "bad_crc", "bad_data", "truncated")
LINK_REASONS = MALFORMED_REASONS + ("unknown_message", "foreign_address")

#: Datagrams (or stream messages) handled per ``receive`` call.
RECEIVE_BATCH = 64
#: UDP receive buffer asked of the kernel (bytes; it may grant less): a burst of junk is
#: absorbed instead of pushing the vehicle's frames out.
RECEIVE_BUFFER = 1 << 20

_NOT_VEHICLES = (mavlink.MAV_TYPE_GCS, mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_TYPE_GIMBAL,
                 mavlink.MAV_TYPE_ADSB, mavlink.MAV_TYPE_CAMERA)


class LinkError(RuntimeError):
    """The vehicle cannot be reached (no heartbeat, bad connection string)."""


def is_autopilot_heartbeat(msg: Any) -> bool:
    return (msg.get_type() == "HEARTBEAT" and msg.type not in _NOT_VEHICLES
            and msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID)


@dataclass
class _Command:
    command: int
    params: tuple[float, ...]
    on_done: Callable[[int | None], None]
    attempts_left: int
    sent_at: float = 0.0
    confirmation: int = 0


@dataclass
class CommandQueue:
    """COMMAND_LONGs sent one at a time, each until acknowledged or out of attempts.

    ``on_done(result)`` gets the MAV_RESULT of the ack, or None when none came.
    """

    send: Callable[[int, tuple[float, ...], int], None]
    timeout_s: float = 1.0
    attempts: int = 2
    clock: Callable[[], float] = time.monotonic
    queue: deque[_Command] = field(default_factory=deque)
    in_flight: _Command | None = None

    def submit(self, command: int, params: tuple[float, ...], on_done: Callable[[int | None], None]) -> None:
        self.queue.append(_Command(command, tuple(params) + (0.0,) * (7 - len(params)), on_done, self.attempts))
        if self.in_flight is None:
            self._next()

    def _next(self) -> None:
        if self.in_flight is None and self.queue:
            self.in_flight = self.queue.popleft()
            self._send(self.in_flight)

    def _send(self, cmd: _Command) -> None:
        cmd.sent_at = self.clock()
        cmd.attempts_left -= 1
        self.send(cmd.command, cmd.params, cmd.confirmation)
        cmd.confirmation += 1

    def _finish(self, result: int | None) -> None:
        cmd, self.in_flight = self.in_flight, None
        assert cmd is not None
        cmd.on_done(result)  # may drop queued commands before the next one goes out
        self._next()

    def on_ack(self, msg: Any) -> None:
        if self.in_flight is None or msg.command != self.in_flight.command:
            return
        if msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
            self.in_flight.sent_at = self.clock()
            return
        self._finish(msg.result)

    def tick(self) -> None:
        cmd = self.in_flight
        if cmd is None or self.clock() - cmd.sent_at < self.timeout_s:
            return
        if cmd.attempts_left > 0:
            self._send(cmd)
        else:
            self._finish(None)

    def drop(self, command: int) -> None:
        """Forget the queued (not yet sent) commands of one kind."""
        self.queue = deque(c for c in self.queue if c.command != command)

    @property
    def idle(self) -> bool:
        return self.in_flight is None and not self.queue


class VehicleLink:
    """One MAVLink connection to a vehicle, as seen by the companion."""

    def __init__(self, connect: str, source_system: int = 1, source_component: int = 191,
                 baud: int = 57600, tlog: TlogWriter | None = None,
                 command_timeout_s: float = 1.0, command_attempts: int = 2,
                 peer_timeout_s: float = 3.0, clock: Callable[[], float] = time.monotonic) -> None:
        try:
            self.conn = mavutil.mavlink_connection(connect, baud=baud, source_system=source_system,
                                                   source_component=source_component,
                                                   dialect="ardupilotmega", autoreconnect=True)
        except Exception as err:  # pymavlink raises whatever the transport raises
            raise LinkError(f"cannot open {connect!r}: {err}") from None
        self.connect = connect
        self.tlog = tlog
        self.conn.mav.set_send_callback(self._on_send)
        self._datagrams = isinstance(self.conn, mavutil.mavudp)
        if self._datagrams:
            try:
                self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECEIVE_BUFFER)
            except OSError:
                pass
        self.target_system = 0
        self.target_component = 0
        self.vehicle_type: int | None = None
        self.rejected: Counter[str] = Counter()
        self.peer: Any = None  # the vehicle's address (UDP), once found
        self.peer_timeout_s = peer_timeout_s
        self.peer_changes = 0
        self._peer_heard = 0.0
        self._clock = clock
        self.received = 0
        self.unused = 0  # valid messages from the vehicle the companion does not read (logged, not decoded)
        # pymavlink's parser for everything when it is told to ignore CRCs
        self._frames = FrameReader(mavlink) if self._datagrams and not mavlink.MAVLINK_IGNORE_CRC else None
        self.sent = 0
        self.stream_method: str | None = None
        self.stream_results: dict[str, int | None] = {}
        self.extra_streams: tuple[str, ...] = ()  # names in OPTIONAL_STREAMS, asked for too
        self.commands = CommandQueue(self._send_command, command_timeout_s, command_attempts)
        self.vehicle_mode: int | None = None

    # -- I/O ---------------------------------------------------------------------------
    def _on_send(self, msg: Any) -> None:
        self.sent += 1
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())

    def wait_readable(self, timeout_s: float) -> None:
        fd = getattr(self.conn, "fd", None)
        if fd is None:
            time.sleep(min(timeout_s, 0.01))
            return
        try:
            select.select([fd], [], [], max(0.0, timeout_s))
        except (OSError, ValueError):
            time.sleep(min(timeout_s, 0.01))

    @property
    def malformed(self) -> int:
        """Input that was not MAVLink at all (bad prefix, CRC, length, a cut-off frame)."""
        return sum(self.rejected[r] for r in MALFORMED_REASONS)

    def receive(self, max_batches: int = RECEIVE_BATCH) -> list[Any]:
        """The messages of up to ``max_batches`` datagrams waiting now; refused input is counted."""
        out = []
        tlog = self.tlog
        for _ in range(max_batches):
            batch = self._read()
            if batch is None:
                return out
            if type(batch) is tuple:  # read from the headers: all valid and the vehicle's
                msgs, frames = batch
                self.received += len(frames)
                self.unused += len(frames) - len(msgs)
                if tlog is not None:
                    tlog.write_many(frames)  # in arrival order, one write per datagram
                for msg in msgs:
                    self._bookkeep(msg)
                out += msgs
                continue
            for msg in batch:
                kind = msg.get_type()
                if kind == "BAD_DATA":
                    self._count_bad(msg)
                    continue
                if kind.startswith("UNKNOWN_"):
                    self.rejected["unknown_message"] += 1
                    continue
                self.received += 1
                if self.tlog is not None:
                    self.tlog.write(msg.get_msgbuf())
                self._bookkeep(msg)
                out.append(msg)
        return out

    def _count_bad(self, msg: Any) -> None:
        reason = str(getattr(msg, "reason", ""))
        if reason == "Invalid signature":
            return  # counted by the signing layer (unsigned, bad_signature, replayed)
        if reason.startswith("Bad prefix"):
            self.rejected["bad_prefix"] += 1
        elif "CRC" in reason:
            self.rejected["bad_crc"] += 1
        else:
            self.rejected["bad_data"] += 1

    def _read(self) -> list[Any] | tuple[list[Any], list[bytes]] | None:
        """The messages of the next datagram (UDP) or the next message (streams); None when idle.
        A datagram read from its headers (``companion.frames``) is a tuple: (the messages the
        companion uses, the other frames' bytes)."""
        if not self._datagrams:
            try:
                msg = self.conn.recv_msg()
            except Exception:  # a packet pymavlink cannot decode: drop it, keep the link
                self.rejected["bad_data"] += 1
                return []
            return None if msg is None else [msg]
        got = self._recv_datagram()
        if got is None:
            return None
        data, addr = got
        foreign = self.peer is not None and addr != self.peer
        if foreign and self._clock() - self._peer_heard < self.peer_timeout_s:
            self.rejected["foreign_address"] += 1
            return []
        if data[:1] not in (b"\xfd", b"\xfe"):  # a MAVLink sender's datagram starts with a packet
            self.rejected["bad_prefix"] += 1
            return []
        others = self._only_other_senders(data) if self.peer is not None else 0
        if others:  # nothing for the companion in it: refused from the headers, no CRC, no decode
            self.rejected["other_sender"] += others
            return []
        if (self._frames is not None and addr == self.peer and self.target_system
                and self.conn.mav.signing.secret_key is None):
            read = self._frames.read(data, (self.target_system, self.target_component))
            if read is not None:
                self._peer_heard = self._clock()
                for msg in read[0]:
                    msg._src_addr = addr
                return read
        try:
            batch = self.conn.mav.parse_buffer(data) or []
        except Exception:
            self.rejected["bad_data"] += 1
            batch = []
        # A UDP datagram carries whole packets: a broken one must not swallow the next datagram.
        if self.conn.mav.buf_len() > 0:
            self.rejected["truncated"] += 1
            self._reset_parser()
        if foreign:  # the vehicle's address has gone silent: follow it only to its own HEARTBEAT
            if not any(self._is_vehicle_heartbeat(m) for m in batch):
                self.rejected["foreign_address"] += 1
                return []
            self.lock_peer(addr)
            self.peer_changes += 1
        if addr == self.peer:
            self._peer_heard = self._clock()
        for msg in batch:
            msg._src_addr = addr
        return batch

    def _only_other_senders(self, data: bytes) -> int:
        """The number of packets if the datagram is whole packets all from senders other than
        the vehicle (read from the headers only), else 0 (then pymavlink parses it)."""
        vehicle = (self.target_system, self.target_component)
        pos, n, count = 0, len(data), 0
        while pos < n:
            magic = data[pos]
            if magic == 0xFD and n - pos >= 10:
                sender = (data[pos + 5], data[pos + 6])
                pos += 12 + data[pos + 1] + (13 if data[pos + 2] & 0x01 else 0)
            elif magic == 0xFE and n - pos >= 6:
                sender = (data[pos + 3], data[pos + 4])
                pos += 8 + data[pos + 1]
            else:
                return 0
            if sender == vehicle:
                return 0
            count += 1
        return count if pos == n else 0

    def _recv_datagram(self) -> tuple[bytes, Any] | None:
        """One datagram and its sender, without pymavlink's client bookkeeping; None when idle."""
        conn = self.conn
        try:
            data, addr = conn.port.recvfrom(65535)
        except (BlockingIOError, InterruptedError):
            return None
        except OSError as err:
            if err.errno in (errno.EAGAIN, errno.EWOULDBLOCK, errno.ECONNREFUSED):
                return None  # ECONNREFUSED: an ICMP error for a datagram we sent; nothing to read
            raise
        if conn.udp_server and self.peer is None:  # before the vehicle is found, answer every sender
            conn.clients.add(addr)
            conn.clients_last_alive[addr] = time.time()
        return data, addr

    def _is_vehicle_heartbeat(self, msg: Any) -> bool:
        return (msg.get_type() == "HEARTBEAT" and is_autopilot_heartbeat(msg)
                and msg.get_srcSystem() == self.target_system)

    def lock_peer(self, addr: Any) -> None:
        """Listen to (and, when listening, send to) this address only."""
        self.peer = addr
        self._peer_heard = self._clock()
        conn = self.conn
        if getattr(conn, "udp_server", False) and addr is not None:
            conn.clients = {addr}
            conn.clients_last_alive = {addr: time.time()}

    def _reset_parser(self) -> None:
        mav = self.conn.mav
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2
        mav.have_prefix_error = False

    def _bookkeep(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind == "COMMAND_ACK" and self._from_vehicle(msg):
            self.commands.on_ack(msg)
        elif kind == "HEARTBEAT" and self._from_vehicle(msg) and is_autopilot_heartbeat(msg):
            self.vehicle_mode = msg.custom_mode

    def _from_vehicle(self, msg: Any) -> bool:
        return self.target_system != 0 and msg.get_srcSystem() == self.target_system

    def close(self) -> None:
        try:
            self.conn.close()
        except Exception:
            pass

    # -- start-up ------------------------------------------------------------------------
    def send_heartbeat(self) -> None:
        self.conn.mav.heartbeat_send(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID,
                                     0, 0, mavlink.MAV_STATE_ACTIVE)

    def wait_vehicle(self, timeout_s: float, should_stop: Callable[[], bool] = lambda: False
                     ) -> tuple[Any, list[Any]]:
        """Block until an autopilot HEARTBEAT comes (sending ours at 1 Hz); take its ids.

        Returns the heartbeat and the messages that came with or before it (a lockstep
        vehicle may already have sent its first frame), for the caller to handle.
        """
        deadline = time.monotonic() + timeout_s
        next_heartbeat = 0.0
        backlog: deque[Any] = deque(maxlen=200)
        while time.monotonic() < deadline and not should_stop():
            now = time.monotonic()
            if now >= next_heartbeat:
                self.send_heartbeat()
                next_heartbeat = now + 1.0
            for msg in self.receive():
                backlog.append(msg)
                if self.target_system == 0 and is_autopilot_heartbeat(msg):
                    self.target_system = msg.get_srcSystem()
                    self.target_component = msg.get_srcComponent()
                    self.vehicle_type = msg.type
                    self.vehicle_mode = msg.custom_mode
                    if self._datagrams:
                        self.lock_peer(getattr(msg, "_src_addr", None))
                    heartbeat = msg
            if self.target_system != 0:
                return heartbeat, list(backlog)
            self.wait_readable(min(0.1, max(0.0, deadline - time.monotonic())))
        raise LinkError(f"no autopilot HEARTBEAT on {self.connect} within {timeout_s:g} s")

    # -- commands ------------------------------------------------------------------------
    def _send_command(self, command: int, params: tuple[float, ...], confirmation: int) -> None:
        self.conn.mav.command_long_send(self.target_system, self.target_component, command,
                                        confirmation, *params)

    def request_streams(self, rate_hz: float, on_done: Callable[[str], None] | None = None) -> None:
        """SET_MESSAGE_INTERVAL for each stream; REQUEST_DATA_STREAM if any goes unaccepted."""
        interval_us = 1e6 / rate_hz
        ids = dict(STREAMED_MESSAGES, **{name: OPTIONAL_STREAMS[name][0] for name in self.extra_streams})
        names = list(ids)

        def finished(name: str) -> Callable[[int | None], None]:
            def done(result: int | None) -> None:
                self.stream_results[name] = result
                if self.stream_method is not None:
                    return
                if result != mavlink.MAV_RESULT_ACCEPTED:
                    self.commands.drop(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL)
                    self.request_data_streams(rate_hz)
                    self.stream_method = "REQUEST_DATA_STREAM"
                elif name == names[-1]:
                    self.stream_method = "SET_MESSAGE_INTERVAL"
                if self.stream_method and on_done:
                    on_done(self.stream_method)
            return done

        for name in names:
            self.commands.submit(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL,
                                 (float(ids[name]), interval_us), finished(name))

    def request_data_streams(self, rate_hz: float) -> None:
        rate = max(1, min(65535, int(round(rate_hz))))
        for stream in LEGACY_STREAMS + tuple(OPTIONAL_STREAMS[name][1] for name in self.extra_streams):
            self.conn.mav.request_data_stream_send(self.target_system, self.target_component, stream, rate, 1)

    def mode_number(self, name: str) -> int:
        mapping = mavutil.mode_mapping_byname(self.vehicle_type or mavlink.MAV_TYPE_FIXED_WING) or {}
        if name not in mapping:
            raise LinkError(f"mode {name!r} unknown for this vehicle; known: {', '.join(mapping)}")
        return mapping[name]

    def set_mode(self, name: str, on_done: Callable[[int | None], None] | None = None) -> int:
        """DO_SET_MODE (custom mode); the legacy SET_MODE message if it goes unacknowledged."""
        number = self.mode_number(name)

        def done(result: int | None) -> None:
            if result is None:
                self.conn.mav.set_mode_send(self.target_system, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, number)
            if on_done:
                on_done(result)

        self.commands.submit(mavlink.MAV_CMD_DO_SET_MODE,
                             (float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(number)), done)
        return number

    # -- setpoints -------------------------------------------------------------------------
    def send_bank_setpoint(self, time_boot_ms: int, bank_rad: float) -> None:
        """SET_ATTITUDE_TARGET for the paper's bank ``bank_rad`` (sent as NED roll = -bank)."""
        self.conn.mav.set_attitude_target_send(
            time_boot_ms, self.target_system, self.target_component, ROLL_ONLY_TYPE_MASK,
            roll_quaternion(roll_from_bank(bank_rad)), 0.0, 0.0, 0.0, 0.0)

    def send_attitude_setpoint(self, time_boot_ms: int, bank_rad: float, pitch_rad: float) -> None:
        """SET_ATTITUDE_TARGET for bank ``bank_rad`` (NED roll = -bank) and pitch ``pitch_rad`` (nose up),
        yaw 0 and ignored (``ROLL_PITCH_TYPE_MASK``)."""
        self.conn.mav.set_attitude_target_send(
            time_boot_ms, self.target_system, self.target_component, ROLL_PITCH_TYPE_MASK,
            roll_pitch_quaternion(roll_from_bank(bank_rad), pitch_rad), 0.0, 0.0, 0.0, 0.0)

    def send_named_value(self, time_boot_ms: int, name: str, value: float) -> None:
        """NAMED_VALUE_FLOAT (name up to 10 characters): what the controller adapted, for the log."""
        self.conn.mav.named_value_float_send(time_boot_ms, name.encode()[:10], float(value))
