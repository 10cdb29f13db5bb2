"""The companion process against a plain pymavlink fake vehicle on real UDP loopback.

The fake vehicle is written here with pymavlink alone: it answers (or ignores) commands,
streams a scripted state in lockstep (one tick = GLOBAL_POSITION_INT, VFR_HUD, WIND,
ATTITUDE last, all stamped alike) and records what the companion sends back.
"""

from __future__ import annotations

import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

mavutil.set_dialect("ardupilotmega")
mavlink = mavutil.mavlink

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
TICK_MS = 20


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class FakeVehicle:
    """An ArduPlane-like endpoint: sysid 1 compid 1, custom modes, lockstep telemetry."""

    def __init__(self, port: int, ack_commands: bool = True, signing_key: bytes | None = None) -> None:
        self.conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1,
                                               source_component=1, dialect="ardupilotmega")
        if signing_key is not None:
            self.conn.setup_signing(signing_key, sign_outgoing=True,
                                    allow_unsigned_callback=lambda mav, msg_id: False)
        self.ack_commands = ack_commands
        self.custom_mode = 0  # MANUAL
        self.t_ms = 0
        self.received: list = []
        self.setpoints: dict[int, object] = {}
        self.sent_attitude_ms: list[int] = []
        self.companion: subprocess.Popen | None = None  # stop waiting for setpoints once it exits
        self.tick_ms = TICK_MS

    def close(self) -> None:
        self.conn.close()

    def of_type(self, kind: str) -> list:
        return [m for m in self.received if m.get_type() == kind]

    def heartbeat(self) -> None:
        self.conn.mav.heartbeat_send(mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                     mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, self.custom_mode,
                                     mavlink.MAV_STATE_ACTIVE)

    def pump(self, timeout_s: float = 0.0) -> None:
        deadline = time.monotonic() + timeout_s
        while True:
            msg = self.conn.recv_msg()
            if msg is None:
                if time.monotonic() >= deadline:
                    return
                self.conn.select(max(0.0, min(0.01, deadline - time.monotonic())))
                continue
            if msg.get_type() == "BAD_DATA":
                continue
            self.received.append(msg)
            self._answer(msg)

    def _answer(self, msg) -> None:
        kind = msg.get_type()
        if kind == "COMMAND_LONG":
            if msg.command == mavlink.MAV_CMD_DO_SET_MODE:
                self.custom_mode = int(msg.param2)
                self.heartbeat()
            if self.ack_commands:
                self.conn.mav.command_ack_send(msg.command, mavlink.MAV_RESULT_ACCEPTED)
        elif kind == "SET_MODE":
            self.custom_mode = msg.custom_mode
            self.heartbeat()
        elif kind == "SET_ATTITUDE_TARGET":
            self.setpoints[msg.time_boot_ms] = msg

    def wait_companion(self, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not self.of_type("HEARTBEAT"):
            assert time.monotonic() < deadline, "the companion never sent a HEARTBEAT"
            self.heartbeat()
            self.pump(0.2)

    def send_tick(self, V=14.0, z=10.0, climb=0.0, yaw=0.3, wind=5.0, roll=None) -> None:
        t = self.t_ms
        if t % 1000 == 0:
            self.heartbeat()
        if roll is None:
            last = self.setpoints[max(self.setpoints)] if self.setpoints else None
            roll = 2.0 * math.atan2(last.q[1], last.q[0]) if last is not None else 0.0
        self.conn.mav.global_position_int_send(t, 0, 0, int(z * 1000), int(z * 1000), 0, 0,
                                               int(round(-climb * 100)), 0)
        self.conn.mav.vfr_hud_send(V, V, 0, 0, climb, z)
        self.conn.mav.wind_send(0.0, wind, 0.0)
        self.conn.mav.nav_controller_output_send(math.degrees(roll), 0, 0, 0, 0, 0, 0, 0)
        self.conn.mav.attitude_send(t, roll, 0.0, yaw, 0.0, 0.0, 0.0)
        self.sent_attitude_ms.append(t)

    def tick(self, timeout_s: float = 3.0, **state) -> object | None:
        """One lockstep frame: telemetry out, then wait for the setpoint stamped with it."""
        self.send_tick(**state)
        t = self.t_ms
        deadline = time.monotonic() + timeout_s
        while t not in self.setpoints and time.monotonic() < deadline:
            if self.companion is not None and self.companion.poll() is not None:
                break
            self.pump(0.005)
        self.t_ms += self.tick_ms
        return self.setpoints.get(t)


def start_companion(port: int, tmp_path: Path, extra_yaml: str = "", args: tuple[str, ...] = (),
                    preset: str = "case1-esc2", vehicle: FakeVehicle | None = None) -> subprocess.Popen:
    config = tmp_path / "companion.yaml"
    config.write_text(f"preset: {preset}\nlink:\n  connect: udpin:127.0.0.1:{port}\n"
                      f"  heartbeat_timeout_s: 20\n{extra_yaml}")
    proc = subprocess.Popen([PYTHON, "-m", "companion", "--config", str(config), *args], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if vehicle is not None:
        vehicle.companion = proc
    return proc


def finish(proc: subprocess.Popen, vehicle: FakeVehicle, timeout_s: float = 15.0) -> tuple[int, str, str]:
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < deadline:
        vehicle.pump(0.05)  # keep answering (the exit mode change waits for its ack)
    if proc.poll() is None:
        proc.kill()
    out, err = proc.communicate(timeout=5)
    return proc.returncode, out, err


@pytest.fixture
def port() -> int:
    return free_udp_port()


def fly(vehicle: FakeVehicle, seconds: float, **state) -> list:
    return [vehicle.tick(**state) for _ in range(int(round(seconds * 1000 / TICK_MS)))]


def summary_of(out: str) -> str:
    lines = [line for line in out.splitlines() if line.startswith("companion summary:")]
    assert len(lines) == 1, out
    return lines[0]


def test_streams_mode_type_mask_and_stamps(port, tmp_path):
    vehicle = FakeVehicle(port)
    proc = start_companion(port, tmp_path, "  mode_at_exit: FBWA\n", ("--duration", "1.0"), vehicle=vehicle)
    try:
        vehicle.wait_companion()
        vehicle.pump(0.3)  # stream requests and the mode change come first
        fly(vehicle, 1.2)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err

    heartbeats = vehicle.of_type("HEARTBEAT")
    assert {(h.type, h.get_srcSystem(), h.get_srcComponent()) for h in heartbeats} == \
        {(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, 1, 191)}

    intervals = [m for m in vehicle.of_type("COMMAND_LONG") if m.command == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL]
    assert {int(m.param1) for m in intervals} == {30, 33, 74, 168, 62}
    assert all(m.param2 == pytest.approx(20000.0) for m in intervals)
    assert not vehicle.of_type("REQUEST_DATA_STREAM")
    assert "streams at 50 Hz by SET_MESSAGE_INTERVAL" in out

    modes = [int(m.param2) for m in vehicle.of_type("COMMAND_LONG") if m.command == mavlink.MAV_CMD_DO_SET_MODE]
    assert modes[0] == 15 and modes[-1] == 5  # GUIDED at start, FBWA at exit
    assert vehicle.custom_mode == 5
    assert "vehicle mode GUIDED" in out

    setpoints = vehicle.of_type("SET_ATTITUDE_TARGET")
    # one setpoint per ATTITUDE, stamped with it, from the first ATTITUDE on
    stamps = [m.time_boot_ms for m in setpoints]
    assert stamps == vehicle.sent_attitude_ms[:len(stamps)]
    assert len(stamps) >= 50
    for m in setpoints:
        assert m.type_mask == 0b11000110
        assert (m.target_system, m.target_component) == (1, 1)
        assert m.q[2] == 0 and m.q[3] == 0
        assert math.isclose(m.q[0] ** 2 + m.q[1] ** 2, 1.0, rel_tol=1e-6)
    rolls = [2 * math.atan2(m.q[1], m.q[0]) for m in setpoints]
    assert max(rolls) - min(rolls) > 0.1  # the ESC dithers the bank
    assert max(abs(r) for r in rolls) <= math.radians(60) + 1e-6  # default bank limit

    summary = summary_of(out)
    assert "streams=SET_MESSAGE_INTERVAL" in summary
    assert re.search(r"flown=1\.0\ds", summary), summary
    assert sum(1 for line in out.splitlines() if line.startswith("t=")) >= 1  # status lines


def test_stream_request_falls_back_when_not_acked(port, tmp_path):
    vehicle = FakeVehicle(port, ack_commands=False)
    proc = start_companion(port, tmp_path, "  command_timeout_s: 0.2\n  command_attempts: 1\n"
                           "  guided_at_start: false\n", ("--duration", "0.5"), vehicle=vehicle)
    try:
        vehicle.wait_companion()
        deadline = time.monotonic() + 5
        while not vehicle.of_type("REQUEST_DATA_STREAM") and time.monotonic() < deadline:
            vehicle.pump(0.05)
        fly(vehicle, 0.7)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err
    requests = vehicle.of_type("REQUEST_DATA_STREAM")
    assert {r.req_stream_id for r in requests} == {mavlink.MAV_DATA_STREAM_EXTRA1, mavlink.MAV_DATA_STREAM_EXTRA2,
                                                   mavlink.MAV_DATA_STREAM_EXTRA3, mavlink.MAV_DATA_STREAM_POSITION,
                                                   mavlink.MAV_DATA_STREAM_EXTENDED_STATUS}
    assert all(r.req_message_rate == 50 and r.start_stop == 1 for r in requests)
    # one unacknowledged SET_MESSAGE_INTERVAL is enough to switch: the rest are not sent
    assert len([m for m in vehicle.of_type("COMMAND_LONG")
                if m.command == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL]) == 1
    assert "streams=REQUEST_DATA_STREAM" in summary_of(out)


def fly_stream(port: int, tmp_path: Path, tick_ms: int, frames: int) -> tuple[str, str]:
    """A 1.2 s companion (rate measured over 0.4 s) against a vehicle streaming a frame every
    ``tick_ms``: every frame must be answered and the companion exit 0; its output and summary."""
    vehicle = FakeVehicle(port)
    vehicle.tick_ms = tick_ms
    proc = start_companion(port, tmp_path, "telemetry:\n  rate_window_s: 0.4\n", ("--duration", "1.2"),
                           vehicle=vehicle)
    try:
        vehicle.wait_companion()
        vehicle.pump(0.3)
        answers = [vehicle.tick() for _ in range(frames)]
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err
    assert all(sp is not None for sp in answers)
    return out, summary_of(out)


def test_slow_telemetry_is_warned_and_the_esc_keeps_vehicle_time(port, tmp_path):
    # the vehicle streams at 25 Hz although 50 Hz were asked
    out, summary = fly_stream(port, tmp_path, tick_ms=40, frames=31)
    assert "warning: telemetry at 25.0 Hz, asked 50 Hz" in out
    assert "rate=25.0Hz" in summary
    # two ESC steps per frame only until the rate is measured (0.4 s), then one on the 40 ms period
    assert 5 <= int(re.search(r"catch_up_steps=(\d+)", summary).group(1)) <= 12
    assert "ESC re-timed on the measured frame period 40.0 ms" in out
    assert "esc_retimes=1" in summary


def test_a_40_hz_stream_steps_the_esc_once_per_frame_on_the_measured_period(port, tmp_path):
    """ArduPlane with a 50 Hz loop streams at 40 Hz for 50 asked: no catch-up steps, ESC re-discretised."""
    out, summary = fly_stream(port, tmp_path, tick_ms=25, frames=49)
    assert "rate=40.0Hz" in summary and "catch_up_steps=0" in summary and "esc_retimes=1" in summary
    assert "ESC re-timed on the measured frame period 25.0 ms" in out


def test_link_loss_failsafe_stops_and_resumes(port, tmp_path):
    vehicle = FakeVehicle(port)
    proc = start_companion(port, tmp_path, "envelope:\n  link_loss_s: 0.3\n", ("--duration", "1.1"), vehicle=vehicle)
    try:
        vehicle.wait_companion()
        fly(vehicle, 0.4)
        before_gap = len(vehicle.of_type("SET_ATTITUDE_TARGET"))
        vehicle.pump(1.0)  # telemetry silent for 1 s of wall time
        during_gap = len(vehicle.of_type("SET_ATTITUDE_TARGET")) - before_gap
        after = fly(vehicle, 0.8)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err
    assert during_gap == 0
    assert all(sp is not None for sp in after[:36])  # resumes with the first frame back, to t=1.1 s
    assert "envelope: link_loss engaged" in out and "envelope: link_loss released" in out
    assert "link_loss=1/" in summary_of(out)
    assert "esc_resyncs=0" in summary_of(out)  # the filters restart, no gap is replayed


def test_altitude_floor_levels_the_wings_until_recovery(port, tmp_path):
    vehicle = FakeVehicle(port)
    proc = start_companion(port, tmp_path, "envelope:\n  altitude_floor:\n    floor_m: 3.0\n"
                           "    recovery_m: 5.0\n", ("--duration", "1.68"), vehicle=vehicle)
    try:
        vehicle.wait_companion()
        high = fly(vehicle, 0.5, z=8.0)
        low = fly(vehicle, 0.4, z=2.0)
        between = fly(vehicle, 0.3, z=4.0)  # above the floor, below recovery: still level
        back = fly(vehicle, 0.5, z=6.0)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err

    def roll(sp):
        return 2 * math.atan2(sp.q[1], sp.q[0])

    assert max(abs(roll(sp)) for sp in high) > 0.05
    assert all(roll(sp) == 0.0 for sp in low + between)
    assert max(abs(roll(sp)) for sp in back) > 0.05
    # bumpless hand-back: the first command after recovery is near wings level
    assert abs(roll(back[0])) < 0.1
    assert "envelope: altitude_floor engaged" in out and "envelope: altitude_floor released" in out
    assert "altitude_floor=1/" in summary_of(out)


def test_malformed_packets_and_bad_samples_are_dropped(port, tmp_path):
    vehicle = FakeVehicle(port)
    proc = start_companion(port, tmp_path, "", ("--duration", "1.0"), vehicle=vehicle)
    intruder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        vehicle.wait_companion()
        fly(vehicle, 0.3)
        good = mavlink.MAVLink_attitude_message(1, 0.1, 0, 0, 0, 0, 0).pack(mavlink.MAVLink(None, 1, 1))
        bad_crc = bytearray(good)
        bad_crc[-1] ^= 0xFF
        for junk in (b"\x00" * 40, os.urandom(200), bytes(bad_crc), good[:10], b"\xfd\xff" + os.urandom(30)):
            intruder.sendto(junk, ("127.0.0.1", port))
            vehicle.conn.write(junk)
        fly(vehicle, 0.1)
        nan_frame = vehicle.tick(V=float("nan"))  # a NaN airspeed is refused: the one of 20 ms ago is used
        stale = [vehicle.tick(V=float("nan")) for _ in range(11)]  # 0.22 s of them: that one goes stale
        held = stale[-2]
        rest = fly(vehicle, 0.38)  # to t = 1.0 s, the duration
        code, out, err = finish(proc, vehicle)
    finally:
        intruder.close()
        vehicle.close()
        proc.kill()
    assert code == 0, err
    assert nan_frame is not None and all(sp is not None for sp in stale)
    assert list(stale[-1].q) == list(held.q)  # stale: the ESC does not step, the setpoint is held
    assert all(sp is not None for sp in rest)
    summary = summary_of(out)
    malformed = int(re.search(r"malformed=(\d+)", summary).group(1))
    assert malformed >= 3, summary
    assert "dropped.non_finite=12" in summary and "dropped.stale=" in summary


def test_tlog_after_sigterm_is_readable_by_mavlogdump(port, tmp_path):
    tlog = tmp_path / "flight.tlog"
    vehicle = FakeVehicle(port)
    proc = start_companion(port, tmp_path, "", ("--tlog", str(tlog)), vehicle=vehicle)
    try:
        vehicle.wait_companion()
        fly(vehicle, 0.6)
        proc.send_signal(signal.SIGTERM)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err
    assert "reason=SIGTERM" in summary_of(out)
    dump = subprocess.run([str(Path(PYTHON).parent / "mavlogdump.py"), "--types",
                           "SET_ATTITUDE_TARGET,ATTITUDE,HEARTBEAT", str(tlog)],
                          capture_output=True, text=True, timeout=60)
    assert dump.returncode == 0, dump.stderr
    lines = dump.stdout.splitlines()
    logged_setpoints = [line for line in lines if "SET_ATTITUDE_TARGET" in line]
    sent = vehicle.of_type("SET_ATTITUDE_TARGET")
    assert len(logged_setpoints) == len(sent) >= 25  # every setpoint, to the last one
    assert f"time_boot_ms : {sent[-1].time_boot_ms}," in logged_setpoints[-1]
    assert sum("ATTITUDE {" in line for line in lines) >= 30  # the vehicle's side too
    assert any("MAV_TYPE_ONBOARD_CONTROLLER" in line or "type : 18" in line for line in lines)


def test_signed_link(port, tmp_path):
    key_file = tmp_path / "key.txt"
    key_file.write_text("correct horse battery staple\n")
    from companion.signing import load_signing_key

    key = load_signing_key(key_file)
    vehicle = FakeVehicle(port, signing_key=key)
    proc = start_companion(port, tmp_path, "", ("--duration", "0.4", "--signing-key", str(key_file)), vehicle=vehicle)
    try:
        vehicle.wait_companion()
        frames = fly(vehicle, 0.5)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        proc.kill()
    assert code == 0, err
    assert all(sp is not None for sp in frames[:20])
    assert all(sp.get_signed() for sp in vehicle.of_type("SET_ATTITUDE_TARGET"))


def test_no_vehicle_exits_1(port):
    proc = subprocess.run([PYTHON, "-m", "companion", "--preset", "case1-esc2", "--connect",
                           f"udpin:127.0.0.1:{port}", "--heartbeat-timeout", "0.5"],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert "no autopilot HEARTBEAT" in proc.stderr


@pytest.mark.parametrize("yaml_text, key", [
    ("preset: case1-esc2\nenvelope:\n  bank_limt_deg: 30\n", "envelope.bank_limt_deg"),
    ("preset: case1-esc2\ntelemetry:\n  rate_hz: fast\n", "telemetry.rate_hz"),
    ("preset: case1-esc2\nesc2:\n  c4: -1.0\n", "esc2.c4"),
    ("preset: case1-esc2\nlink:\n  mode_at_exit: HOVER\n", "link.mode_at_exit"),
    ("preset: case7-esc2\n", "preset"),
    ("controller: esc2\nobjective: j3\n", "objective"),
])
def test_bad_config_is_rejected_naming_the_key(tmp_path, capsys, yaml_text, key):
    from companion.__main__ import main

    config = tmp_path / "bad.yaml"
    config.write_text(yaml_text)
    assert main(["--config", str(config)]) == 2
    assert key in capsys.readouterr().err


def test_bad_config_process_exits_2(tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_text("preset: case1-esc2\nenvelope:\n  link_loss_s: -1\n")
    proc = subprocess.run([PYTHON, "-m", "companion", "--config", str(config)], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "envelope.link_loss_s: must be >= 0.01" in proc.stderr


def test_through_mavproxy_ignoring_its_gcs_heartbeats(tmp_path):
    """Vehicle -> MAVProxy (a real one) -> companion, as on an aircraft: the companion must
    lock onto the autopilot, not onto MAVProxy's own GCS heartbeat, and its setpoints must
    reach the vehicle through the forwarder, stamped as before."""
    master_port, companion_port = free_udp_port(), free_udp_port()
    mavproxy = subprocess.Popen(
        [str(Path(PYTHON).parent / "mavproxy.py"), f"--master=udpin:127.0.0.1:{master_port}",
         f"--out=udp:127.0.0.1:{companion_port}", "--daemon", "--non-interactive",
         "--default-modules=link", f"--state-basedir={tmp_path}"],
        cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    vehicle = FakeVehicle(master_port)
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{companion_port}", source_system=255,
                                     source_component=190, dialect="ardupilotmega")
    tlog = tmp_path / "via_mavproxy.tlog"
    proc = start_companion(companion_port, tmp_path, "", ("--duration", "0.8", "--tlog", str(tlog)),
                           vehicle=vehicle)
    try:
        deadline = time.monotonic() + 30
        while not (tlog.exists() and b"\xff\xbe" in tlog.read_bytes()):  # until it logged the GCS (255/190)
            assert time.monotonic() < deadline
            gcs.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            time.sleep(0.1)
        vehicle.wait_companion(timeout_s=30)
        frames = fly(vehicle, 0.82)
        code, out, err = finish(proc, vehicle)
    finally:
        vehicle.close()
        gcs.close()
        proc.kill()
        mavproxy.terminate()
        mavproxy.wait(timeout=10)
    assert code == 0, err
    assert "vehicle sysid=1 compid=1 type=1" in out
    assert all(sp is not None for sp in frames)
    assert [sp.time_boot_ms for sp in frames] == vehicle.sent_attitude_ms[-len(frames):]
    assert "streams=SET_MESSAGE_INTERVAL" in summary_of(out)
    log = mavutil.mavlink_connection(str(tlog), dialect="ardupilotmega")
    heartbeats = set()
    while (m := log.recv_match(type="HEARTBEAT")) is not None:
        heartbeats.add((m.get_srcSystem(), m.type))
    assert (255, mavlink.MAV_TYPE_GCS) in heartbeats  # it heard the GCS first, and ignored it
