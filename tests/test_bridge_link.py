"""The bridge over real UDP: a plain pymavlink reader checks units, frames and the lockstep clock."""

from __future__ import annotations

import math
import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.wind import LogisticWind
from test_bridge_helpers import ALL_STREAMED_IDS, CALM_START, ThreadedBridge


def _fast_streams(b: ThreadedBridge) -> None:
    for msg_id in ALL_STREAMED_IDS:
        b.client.set_interval(msg_id, 20000)  # every 50 Hz tick


def test_reader_decodes_units_and_frames(tmp_path):
    b = ThreadedBridge(tmp_path, CALM_START, lockstep=True, duration_s=3.0)
    try:
        first = b.handshake()
        _fast_streams(b)
        b.client.set_guided()
        b.client.setpoint(first["ATTITUDE"].time_boot_ms, 0.0)
        wind = LogisticWind()
        seen = set()
        previous = None
        bank = 0.35
        for k in range(120):
            frame = b.next_frame()
            att = frame["ATTITUDE"]
            s = b.bridge.plant.state()  # lockstep: the plant waits at this frame's time
            assert att.time_boot_ms == round(s.t * 1000) == round(b.bridge.plant.t * 1000)
            seen |= set(frame)
            assert att.roll == pytest.approx(s.roll, abs=1e-6)
            assert math.remainder(math.pi / 2 - att.yaw - s.psi, 2 * math.pi) == pytest.approx(0, abs=1e-5)
            if "VFR_HUD" in frame:
                assert frame["VFR_HUD"].airspeed == pytest.approx(s.V, rel=1e-6)
                assert frame["VFR_HUD"].climb == pytest.approx(-s.v_down, abs=1e-5)
            if "GLOBAL_POSITION_INT" in frame:
                gpi = frame["GLOBAL_POSITION_INT"]
                assert gpi.time_boot_ms == att.time_boot_ms
                assert gpi.relative_alt == round(s.z * 1000)  # mm
                assert gpi.vz == round(s.v_down * 100)  # cm/s, down positive
                if previous is not None:  # the sign against the physics: vz > 0 means losing height
                    dt = (gpi.time_boot_ms - previous.time_boot_ms) / 1000
                    sink_cm_s = -(gpi.relative_alt - previous.relative_alt) / 10 / dt
                    assert sink_cm_s == pytest.approx((gpi.vz + previous.vz) / 2, abs=8)
                previous = gpi
            if "LOCAL_POSITION_NED" in frame:
                lpn = frame["LOCAL_POSITION_NED"]
                assert (lpn.x, lpn.y, lpn.z) == pytest.approx((s.y, s.x, -s.z), abs=1e-4)
            if "WIND" in frame:
                assert frame["WIND"].direction == pytest.approx(0.0, abs=1e-6)  # from the North
                assert frame["WIND"].speed == pytest.approx(float(wind.speed(s.z)), rel=1e-5)
            if "NAV_CONTROLLER_OUTPUT" in frame and k > 5:
                assert frame["NAV_CONTROLLER_OUTPUT"].nav_roll == pytest.approx(math.degrees(bank), abs=1e-4)
            b.client.setpoint(att.time_boot_ms, bank)
        assert {"HEARTBEAT", "SYS_STATUS", "SYSTEM_TIME", "GLOBAL_POSITION_INT", "LOCAL_POSITION_NED",
                "VFR_HUD", "WIND", "NAV_CONTROLLER_OUTPUT", "ATTITUDE"} <= seen
        # the bank followed the setpoint through the 0.1 s lag
        assert b.bridge.plant.state().roll == pytest.approx(bank, abs=1e-3)
        hb = b.client.last["HEARTBEAT"]
        assert (hb.type, hb.autopilot, hb.custom_mode) == (mavlink.MAV_TYPE_FIXED_WING,
                                                          mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 15)
        assert b.client.last["HEARTBEAT"].get_srcSystem() == 1 and b.client.last["HEARTBEAT"].get_srcComponent() == 1
    finally:
        b.stop()


def test_lockstep_holds_until_heartbeat_then_counts_missed_frames(tmp_path):
    b = ThreadedBridge(tmp_path, {**CALM_START, "lockstep": {"timeout_s": 0.1}}, lockstep=True, duration_s=1.0)
    try:
        # no client HEARTBEAT yet: the same t = 0 frame comes again every timeout, nothing advances
        stamps = [b.next_frame()["ATTITUDE"].time_boot_ms for _ in range(3)]
        assert stamps == [0, 0, 0] and b.bridge.plant.t == 0.0
        b.client.heartbeat()
        _fast_streams(b)
        b.client.setpoint(0, 0.0)
        t_ms = 20
        for k in range(10):  # answered frames: one tick (20 ms) per setpoint
            att = b.next_frame()["ATTITUDE"]
            assert att.time_boot_ms == t_ms
            b.client.setpoint(att.time_boot_ms, 0.0)
            t_ms = att.time_boot_ms + 20
        # unanswered and stale-stamped frames: the plant waits at t_k, then counts a miss
        att = b.next_frame()["ATTITUDE"]
        b.client.setpoint(att.time_boot_ms - 20, 0.0)  # older than t_k: does not release it
        time.sleep(0.05)
        assert round(b.bridge.plant.t * 1000) == att.time_boot_ms
        for _ in range(2):
            att = b.next_frame()["ATTITUDE"]
        assert b.bridge.missed_frames == 2  # the stale-stamped frame and the unanswered one
        b.client.setpoint(att.time_boot_ms, 0.0)
        b.client.answer = True
        summary = b.finish()
        assert summary.missed_frames == 2
        assert summary.sim_time_s == pytest.approx(1.0, abs=1e-9)  # physics on the telemetry clock
        assert b.bridge.plant.dt == pytest.approx(0.005) and b.bridge.pacing.steps_per_tick == 4
    finally:
        b.stop()


def test_realtime_never_waits_and_keeps_wall_pace(tmp_path):
    b = ThreadedBridge(tmp_path, CALM_START, lockstep=False, duration_s=0.6)
    try:
        b.handshake()  # wait_for_heartbeat: starts on it; no setpoints ever sent
        start = time.monotonic()
        while b.thread.is_alive() and time.monotonic() - start < 5:
            b.client.poll(0.05)
        summary = b.finish()
        assert summary.missed_frames == 0 and summary.sim_time_s == pytest.approx(0.6, abs=1e-6)
        assert summary.wall_time_s >= 0.55  # paced by the wall clock, never faster
        assert "rate=" in summary.line() and "x_realtime" in summary.line()
    finally:
        b.stop()


@pytest.mark.parametrize("bridge_side, client_side", [("udpin", "udpout"), ("tcpin", "tcp")])
def test_listening_connection_strings(tmp_path, bridge_side, client_side):
    import threading

    from sitl.bridge.cli import build
    from sitl.bridge.responder import Responder
    from test_bridge_helpers import free_udp_port, write_config

    port = free_udp_port()
    config = write_config(tmp_path, {**CALM_START, "lockstep": {"timeout_s": 0.2}})
    bridge = build("point-mass", "logistic", f"{bridge_side}:127.0.0.1:{port}", True, 0.5, config)
    result = {}
    thread = threading.Thread(target=lambda: result.update(summary=bridge.run()), daemon=True)
    thread.start()
    client = Responder(f"{client_side}:127.0.0.1:{port}", lambda t: 0.1)
    try:
        client.answer = True
        client.heartbeat()
        end = time.monotonic() + 10
        while thread.is_alive() and time.monotonic() < end:
            client.poll(0.02)
        thread.join(5)
    finally:
        bridge.close()
        client.close()
    summary = result["summary"]
    assert summary.sim_time_s == pytest.approx(0.5) and client.received.get("ATTITUDE", 0) >= 5
    # udpin sends the t = 0 frame again to the first client at once; over tcpin a frame written
    # before the connection was accepted comes again after the timeout (at most one miss)
    assert summary.missed_frames == 0 if bridge_side == "udpin" else summary.missed_frames <= 1
