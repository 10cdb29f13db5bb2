"""The bridge's hot-path shortcuts against pymavlink: same bytes out, same setpoints in, same vehicle."""

from __future__ import annotations

import math
import random
import struct

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.bridge.config import load_config
from sitl.bridge.fastpack import TelemetryPacker, parse_setpoints
from sitl.bridge.link import Link
from sitl.bridge.streams import STREAMED
from sitl.bridge.telemetry_out import STREAMED_ARGS, Frame, encode
from sitl.bridge.vehicle import MODES, Vehicle
from sitl.plants.base import VehicleState
from test_bridge_helpers import CALM_START, ThreadedBridge

FIELDS = ("t", "x", "y", "z", "V", "gamma", "psi", "roll", "pitch", "yaw", "p", "q", "r", "v_north", "v_east",
          "v_down", "wind_north", "wind_east", "alpha", "CL", "load_factor")


def _random_state(rng: random.Random) -> VehicleState:
    values = {name: rng.uniform(-50.0, 50.0) for name in FIELDS}
    values.update(z=rng.choice([0.0, rng.uniform(0, 300), 1e7]), yaw=rng.uniform(-10, 10),
                  v_north=rng.choice([0.0, rng.uniform(-400, 400)]), alpha=rng.choice([math.nan, 0.1]))
    return VehicleState(**values)


def _vehicle(mode: str = "GUIDED") -> Vehicle:
    v = Vehicle(load_config())
    v.set_mode(MODES[mode])
    return v


def test_telemetry_packer_writes_what_pymavlink_writes():
    rng = random.Random(7)
    reference = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    fast_mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    packer = TelemetryPacker(fast_mav, STREAMED_ARGS)
    vehicle = _vehicle()
    vehicle.dropped["bad_data"] = 70000  # past the u16 clamp
    for tick in range(300):  # past sequence-number wraps, every subset order the schedule makes
        vehicle._bank_rad = rng.uniform(-1.5, 1.5)
        vehicle.ditched = tick % 7 == 0
        vehicle.mode = rng.choice(list(MODES.values()))
        frame = Frame(tick * 20, _random_state(rng), vehicle, 1_700_000_000_000_000)
        names = [n for n in STREAMED if rng.random() < 0.6]
        expected = b""
        for name in names:
            expected += encode(name, frame).pack(reference)
            reference.seq = (reference.seq + 1) % 256
        assert packer.pack(names, frame) == expected, names
        assert fast_mav.seq == reference.seq
    assert packer.pack([], frame) == b""


def _setpoint_bytes(mav, stamp=1000, target=(1, 1), mask=0b11000110, q=(1.0, 0.0, 0.0, 0.0)) -> bytes:
    return mavlink.MAVLink_set_attitude_target_message(stamp, *target, mask, list(q), 0.1, 0.2, 0.3, 0.4).pack(mav)


def _pymavlink_fields(data: bytes) -> list[tuple] | None:
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True
    msgs = parser.parse_buffer(data) or []
    if not msgs or any(m.get_type() != "SET_ATTITUDE_TARGET" for m in msgs) or parser.buf_len():
        return None
    return [(m.get_header().srcSystem, m.get_header().srcComponent, m.time_boot_ms, m.target_system,
             m.target_component, m.type_mask, m.q) for m in msgs]


def test_parse_setpoints_reads_what_pymavlink_reads():
    rng = random.Random(3)
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    for _ in range(300):
        q = [rng.choice([0.0, rng.uniform(-1, 1), math.nan, math.inf]) for _ in range(4)]
        frames = [_setpoint_bytes(mav, rng.randrange(2**32), (rng.randrange(256), rng.randrange(256)),
                                  rng.randrange(256), q) for _ in range(rng.choice([1, 1, 2, 3]))]
        data = b"".join(frames)
        got, want = parse_setpoints(data), _pymavlink_fields(data)
        assert want is not None
        assert repr(got) == repr(want)  # repr: NaN compares unequal to itself
    # zero quaternion and zero stamp: MAVLink 2 trims the payload to a few bytes
    short = _setpoint_bytes(mav, 0, (0, 0), 0, (0.0, 0.0, 0.0, 0.0))
    assert short[1] < 39 and parse_setpoints(short) == _pymavlink_fields(short)


def test_parse_setpoints_leaves_everything_else_to_pymavlink():
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    good = _setpoint_bytes(mav)
    heartbeat = mavlink.MAVLink_heartbeat_message(18, 8, 0, 0, 0, 3).pack(mav)
    bad_crc = good[:-1] + bytes([good[-1] ^ 0xFF])
    signed = bytearray(good)
    signed[2] = 1  # the signed flag (the 13-byte signature is missing too)
    v1 = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    v1.WIRE_PROTOCOL_VERSION = "1.0"
    mav1 = mavlink.MAVLink_set_attitude_target_message(0, 1, 1, 198, [1, 0, 0, 0], 0, 0, 0, 0).pack(v1, force_mavlink1=True)
    for data in (heartbeat, good + heartbeat, heartbeat + good, bad_crc, good + bad_crc, bytes(signed), good[:-1],
                 good + b"\x00", b"junk" + good, mav1, good[:11]):
        assert parse_setpoints(data) is None, data
    assert parse_setpoints(good + good) is not None


def test_vehicle_takes_a_fast_setpoint_as_it_takes_a_decoded_one():
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    echo = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    cases = [
        _setpoint_bytes(mav, 100, q=(math.cos(0.2), math.sin(0.2), 0.0, 0.0)),
        _setpoint_bytes(mav, 200, q=(math.cos(2.0), math.sin(2.0), 0.0, 0.0)),  # beyond the roll limit
        _setpoint_bytes(mav, 300, target=(7, 1)),
        _setpoint_bytes(mav, 400, target=(0, 0), q=(0.9, 0.1, 0.0, 0.0)),  # |q| off by more than the tolerance
        _setpoint_bytes(mav, 500, q=(math.nan, 0.0, 0.0, 0.0)),
        _setpoint_bytes(mav, 600, mask=0b11111111, q=(5.0, 0.0, 0.0, 0.0)),  # roll ignored: q not checked
        _setpoint_bytes(echo, 700),  # our own echo
        _setpoint_bytes(mav, 50),  # an older stamp
    ]
    for mode in ("GUIDED", "FBWA"):
        fast, slow = _vehicle(mode), _vehicle(mode)
        parser = mavlink.MAVLink(None)
        parser.robust_parsing = True
        for now_ms, data in enumerate(cases):
            for fields in parse_setpoints(data):
                fast.handle_setpoint(fields, now_ms * 20)
            for msg in parser.parse_buffer(data):
                assert slow.handle(msg, now_ms * 20) == []
            assert fast.bank_command(now_ms * 20) == slow.bank_command(now_ms * 20)
            for attr in ("latest_setpoint_stamp_ms", "setpoints_accepted", "setpoints_outside_guided",
                         "_forced_roll_rad", "_forced_roll_ms"):
                assert getattr(fast, attr) == getattr(slow, attr), (mode, now_ms, attr)
            assert fast.dropped == slow.dropped
        assert fast.dropped["wrong_target"] == 1 and fast.dropped["bad_quaternion"] == 2


def test_signed_links_keep_pymavlink_for_telemetry_and_setpoints():
    link = Link("udpout:127.0.0.1:9", 1, 1, signing_key=bytes(range(32)))
    try:
        assert not link._fast_setpoints
        vehicle = _vehicle()
        frame = Frame(20, _random_state(random.Random(1)), vehicle, 0)
        link.send_telemetry(["ATTITUDE"], frame)  # signed through pymavlink: 13 more bytes than unsigned
        assert link.messages_sent == 1 and link.mav.seq == 1
    finally:
        link.close()
    plain = Link("udpout:127.0.0.1:9", 1, 1)
    try:
        assert plain._fast_setpoints
    finally:
        plain.close()


@pytest.mark.parametrize("payload_len", [1, 20, 39])
def test_parse_setpoints_pads_trimmed_payloads_like_pymavlink(payload_len):
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    full = _setpoint_bytes(mav, 0x01020304, (3, 4), 198, (0.5, -0.5, 0.25, 1.0))
    payload = full[10:-2][:payload_len]
    header = bytes((0xFD, len(payload))) + full[2:10]
    crc = mavlink.x25crc(header[1:] + payload + bytes([mavlink.MAVLink_set_attitude_target_message.crc_extra])).crc
    data = header + payload + struct.pack("<H", crc)
    assert parse_setpoints(data) == _pymavlink_fields(data)


# --- the opt-in waits: re-sending before the HEARTBEAT, spinning before select ---------------------
def test_resend_before_heartbeat_repeats_the_first_frame_sooner_than_the_timeout(tmp_path):
    b = ThreadedBridge(tmp_path, {**CALM_START, "lockstep": {"timeout_s": 5.0, "resend_before_heartbeat_s": 0.05}},
                       lockstep=True, duration_s=0.2)
    try:
        stamps = [b.next_frame(timeout_s=2.0)["ATTITUDE"].time_boot_ms for _ in range(4)]  # 5 s timeout: would fail
        assert stamps == [0, 0, 0, 0] and b.bridge.plant.t == 0.0
        b.client.answer = True
        b.client.heartbeat()
        b.client.setpoint(0, 0.0)
        summary = b.finish()
        assert summary.sim_time_s == pytest.approx(0.2) and summary.missed_frames == 0
    except BaseException:
        b.stop()
        raise


@pytest.mark.parametrize(("spin_s", "timeout_s"), [(0.002, 0.2), (0.1, 0.09)])  # spin shorter, longer
def test_spinning_wait_keeps_lockstep_and_still_counts_missed_frames(tmp_path, spin_s, timeout_s):
    b = ThreadedBridge(tmp_path, {**CALM_START, "lockstep": {"timeout_s": timeout_s, "spin_s": spin_s},
                                  "telemetry": {"stream_rates_hz": {"EXTRA1": 50}}},
                       lockstep=True, duration_s=0.4)
    try:
        b.handshake()
        b.client.setpoint(0, 0.0)
        for _ in range(5):  # answered: one tick per setpoint, no miss
            att = b.next_frame()["ATTITUDE"]
            b.client.setpoint(att.time_boot_ms, 0.0)
        assert b.bridge.missed_frames == 0
        b.next_frame()  # unanswered: the bridge moves on after the timeout, counting a miss
        b.next_frame()
        assert b.bridge.missed_frames >= 1
        b.client.answer = True
        summary = b.finish()
        assert summary.sim_time_s == pytest.approx(0.4) and summary.missed_frames >= 1
    except BaseException:
        b.stop()
        raise
