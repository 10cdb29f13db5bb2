"""`python -m sitl bridge` as a process: fuzzed input, signing, signals, config errors."""

from __future__ import annotations

import math
import os
import random
import signal
import struct
import subprocess
import sys
import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from companion.signing import load_signing_key
from companion.telemetry import roll_quaternion
from sitl.bridge.responder import Responder
from test_bridge_helpers import CALM_START, free_udp_port, write_config

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def start_bridge(tmp_path, *args, overrides=None):
    port = free_udp_port()
    client_key = None
    if "--signing-key" in args:
        client_key = load_signing_key(args[args.index("--signing-key") + 1])
    client = Responder(f"udpin:127.0.0.1:{port}", lambda t: 0.3, signing_key=client_key)
    config = write_config(tmp_path, {**CALM_START, **(overrides or {})})
    proc = subprocess.Popen([sys.executable, "-m", "sitl", "bridge", "--plant", "point-mass", "--connect",
                             f"udpout:127.0.0.1:{port}", "--config", str(config), *args],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, client


def handshake(client, timeout_s=10.0):
    end = time.monotonic() + timeout_s
    while "ATTITUDE" not in client.received:
        assert time.monotonic() < end, "no telemetry from the bridge"
        client.poll(0.05)
    client.heartbeat()
    return next(iter(client.conn.clients))  # the bridge's address


def fly_out(proc, client, timeout_s=20.0):
    end = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < end:
        client.poll(0.02)
    try:
        out, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
        client.close()
    return proc.returncode, out, err


def summary_fields(out: str) -> dict[str, str]:
    line = [ln for ln in out.splitlines() if ln.startswith("bridge summary:")][-1]
    fields = {}
    for token in line.replace("(", " ").replace(")", " ").split()[2:]:
        if "=" in token:
            k, v = token.split("=", 1)
            fields[k] = v
    return fields


def _unknown_frame(msg_id: int, payload: bytes) -> bytes:
    header = struct.pack("<BBBBBBBHB", 0xFD, len(payload), 0, 0, 0, 255, 190, msg_id & 0xFFFF, msg_id >> 16)
    return header + payload + b"\x00\x00"


def test_fuzzed_input_is_dropped_counted_and_the_vehicle_flies_on(tmp_path):
    proc, client = start_bridge(tmp_path, "--lockstep", "--duration", "4", overrides={"lockstep": {"timeout_s": 0.2}})
    try:
        bridge_addr = handshake(client)
        client.set_guided()
        client.set_interval(mavlink.MAVLINK_MSG_ID_ATTITUDE, 20000)  # a lockstep frame every tick
        client.set_interval(mavlink.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT, 20000)
        send = lambda data: client.conn.port.sendto(data, bridge_addr)  # noqa: E731
        enc = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
        for _ in range(20):
            client.poll(0.01)

        def att_target(q, target=(1, 1)):
            return mavlink.MAVLink_set_attitude_target_message(0, *target, 0b11000110, q, 0, 0, 0, 0).pack(enc)

        # exactly countable malformed input, each in its own datagram
        for q in ([math.nan, 0, 0, 0], [0, math.nan, 0, 0], [math.inf, 0, 0, 0], [0, 0, 0, 0],
                  [3, 0, 0, 0], [0.5, 0.5, 0, 0], [1.1, 0, 0, 0]):
            send(att_target(q))
        for _ in range(5):
            send(att_target(roll_quaternion(1.0), target=(2, 1)))
        for i in range(5):
            send(_unknown_frame(60000 + i, b"\x01\x02\x03"))  # ids no dialect defines
        for _ in range(20):
            client.poll(0.01)
        # garbage: random bytes, corrupted CRCs, truncated frames
        rng = random.Random(3)
        good = mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3).pack(enc)
        for i in range(40):
            send(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300))))
            bad = bytearray(good)
            bad[-3] ^= 0xFF
            send(bytes(bad))
            send(good[: rng.randrange(1, len(good) - 1)])
            client.poll(0.005)
        rc, out, err = fly_out(proc, client)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc == 0, err
    f = summary_fields(out)
    assert (f["bad_quaternion"], f["wrong_target"]) == ("7", "5"), out
    assert int(f["unknown_message"]) >= 5 and int(f["bad_data"]) >= 40, out  # random bytes add to both
    assert f["end"] == "duration" and f["sim_time"] == "4.000s" and f["ditched"] == "no", out
    assert int(f["setpoints"]) > 150, out  # it flew on through the garbage, answered frame by frame
    assert client.last["ATTITUDE"].time_boot_ms == 4000
    assert client.last["NAV_CONTROLLER_OUTPUT"].nav_roll == pytest.approx(math.degrees(0.3), abs=1e-4)
    assert "dropped input (bad_quaternion)" in err and "dropped input (bad_data)" in err


def test_signing_ignores_and_counts_unsigned_setpoints(tmp_path):
    key_file = tmp_path / "key.txt"
    key_file.write_text("albatross over the waves\n")
    proc, client = start_bridge(tmp_path, "--lockstep", "--duration", "1", "--signing-key", str(key_file),
                                overrides={"lockstep": {"timeout_s": 0.1}})
    try:
        bridge_addr = handshake(client)
        client.set_guided()
        client.set_interval(mavlink.MAVLINK_MSG_ID_ATTITUDE, 20000)
        client.set_interval(mavlink.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT, 20000)
        unsigned = mavlink.MAVLink(None, srcSystem=1, srcComponent=191)
        for _ in range(6):
            msg = mavlink.MAVLink_set_attitude_target_message(0, 1, 1, 0b11000110, roll_quaternion(-0.5), 0, 0, 0, 0)
            client.conn.port.sendto(msg.pack(unsigned), bridge_addr)
        rc, out, err = fly_out(proc, client)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc == 0, err
    f = summary_fields(out)
    assert f["unsigned"] == "6", out
    assert int(f["setpoints"]) >= 45 and f["missed_lockstep_frames"] == "0", out  # signed ones fly
    assert client.last["ATTITUDE"]._signed and client.last["HEARTBEAT"]._signed
    assert client.last["NAV_CONTROLLER_OUTPUT"].nav_roll == pytest.approx(math.degrees(0.3), abs=1e-4)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_signals_end_cleanly_with_summary(tmp_path, signum):
    proc, client = start_bridge(tmp_path)  # real time, no duration: runs until stopped
    try:
        handshake(client)
        for _ in range(10):
            client.poll(0.02)
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
        client.close()
    assert proc.returncode == 0, err
    f = summary_fields(out)
    assert f["end"] == signal.Signals(signum).name and f["mode"] == "realtime" and float(f["sim_time"].rstrip("s")) > 0


def _main_exit_code(argv) -> int:
    """The CLI's exit code, in-process (the parent parser's imports make a process cost a second)."""
    from sitl.__main__ import main

    try:
        return main([str(a) for a in argv])
    except SystemExit as exit_:
        return int(exit_.code)


@pytest.mark.parametrize("config_text, key", [
    ("telemetry: {tick_rate_hz: -5}", "telemetry.tick_rate_hz"),
    ("vehicle: {sysidd: 3}", "vehicle.sysidd"),
    ("plant: {point_mass: {physics_rate_hz: 210}}", "plant.point_mass.physics_rate_hz"),
    ("initial: {V: fast}", "initial.V"),
    ("params: {ROLL_LIMIT_DEG: 120}", "params.ROLL_LIMIT_DEG"),
    ("wind: {log: {z0: 20}}", "wind.log.z_ref"),
    ("telemetry: [1, 2", "line"),
])
def test_config_errors_exit_2_naming_the_key(capsys, tmp_path, config_text, key):
    path = tmp_path / "bad.yaml"
    path.write_text(config_text)
    assert _main_exit_code(["bridge", "--config", path, "--duration", "1"]) == 2
    captured = capsys.readouterr()
    assert key in captured.err and "bridge summary" not in captured.out


def test_bad_arguments_exit_2(capsys, tmp_path):
    assert _main_exit_code(["bridge", "--duration", "-1"]) == 2
    assert _main_exit_code(["bridge", "--signing-key", tmp_path / "nope.key"]) == 2
    assert "nope.key" in capsys.readouterr().err
    assert _main_exit_code(["bridge", "--plant", "balloon"]) == 2


def test_config_error_exit_code_of_the_process(run_cli, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("lockstep: {timeout_s: 0}")
    result = run_cli("sitl", "bridge", "--config", path, timeout=60)
    assert result.returncode == 2 and "lockstep.timeout_s" in result.stderr
