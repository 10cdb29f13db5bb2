"""The bridge around the JSBSim albatross: lockstep clock, conversions and setpoints on real 6-DOF physics."""

from __future__ import annotations

import math

import pytest

from sitl.wind import LogisticWind
from test_bridge_helpers import ALL_STREAMED_IDS, CALM_START, ThreadedBridge


def test_jsbsim_bridge_lockstep_flies_the_setpoint(tmp_path):
    b = ThreadedBridge(tmp_path, CALM_START, lockstep=True, duration_s=2.0, plant="jsbsim")
    try:
        first = b.handshake()
        for msg_id in ALL_STREAMED_IDS:
            b.client.set_interval(msg_id, 20000)
        b.client.set_guided()
        b.client.setpoint(first["ATTITUDE"].time_boot_ms, 0.0)
        bank = math.radians(25)
        wind = LogisticWind()
        frames = 0
        while True:
            frame = b.next_frame()
            att = frame["ATTITUDE"]
            s = b.bridge.plant.state()
            assert att.time_boot_ms == round(b.bridge.plant.t * 1000)
            assert att.roll == pytest.approx(s.roll, abs=1e-6)
            assert math.remainder(att.yaw - s.yaw, 2 * math.pi) == pytest.approx(0, abs=1e-5)
            if "GLOBAL_POSITION_INT" in frame:
                gpi = frame["GLOBAL_POSITION_INT"]
                assert (gpi.relative_alt, gpi.vz) == (round(s.z * 1000), round(s.v_down * 100))
            if "VFR_HUD" in frame:
                assert frame["VFR_HUD"].airspeed == pytest.approx(s.V, rel=1e-5)
            if "WIND" in frame:
                assert frame["WIND"].direction == pytest.approx(0.0, abs=1e-6)
                assert frame["WIND"].speed == pytest.approx(float(wind.speed(s.z)), rel=1e-4)
            frames += 1
            if att.time_boot_ms >= 2000:
                break
            b.client.setpoint(att.time_boot_ms, bank)
        summary = b.finish()
        assert summary.missed_frames == 0 and summary.sim_time_s == pytest.approx(2.0, abs=1e-6)
        assert frames == 100 and b.bridge.pacing.steps_per_tick == 3  # 150 Hz physics under 50 Hz telemetry
        assert frame["NAV_CONTROLLER_OUTPUT"].nav_roll == pytest.approx(25.0, abs=1e-4)
        # JSBSim's own roll loop banked the glider towards the setpoint
        assert math.degrees(frame["ATTITUDE"].roll) == pytest.approx(25.0, abs=5.0)
    finally:
        b.stop()
