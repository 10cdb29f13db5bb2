"""The lift feedback of the pitch setpoint (``setpoint.pitch.feedback``, issue 24 item 2): the CL the
accelerometer measures (SCALED_IMU) corrects the angle of attack the pitch setpoint is made for.
Pure and in-process; its figures through ArduPlane are docs/arduplane.md's."""

from __future__ import annotations

import math

import pytest

from companion.config import load_config
from companion.link import OPTIONAL_STREAMS, mavlink
from companion.loop import loop_from_config
from companion.pitch import LiftFeedback, measured_CL
from companion.telemetry import Telemetry
from companion.telemetry_in import TelemetryAssembler

M, S, RHO, G = 8.5, 0.65, 1.225, 9.80665


def _cfg(**feedback):
    return load_config(preset="soar-loiter-real-sensors", overrides={"setpoint": {"pitch": {
        "enabled": True, "schedule": {"enabled": True}, "feedback": dict({"enabled": True}, **feedback)}}})


def test_the_accelerometer_gives_the_lift_coefficient():
    V = 16.0
    CL = 1.2
    lift = 0.5 * RHO * V * V * S * CL / M  # specific force normal to the airflow
    alpha = math.radians(6.0)
    drag = 0.05 * lift
    # body axes: lift rotated by alpha, drag along the airflow (x forward, z down)
    ax = lift * math.sin(alpha) - drag * math.cos(alpha)
    az = -lift * math.cos(alpha) - drag * math.sin(alpha)
    assert measured_CL(ax, az, alpha, V, M, S, RHO) == pytest.approx(CL, rel=1e-9)
    # wings level, 1 g, no alpha: the weight's CL
    assert measured_CL(0.0, -G, 0.0, V, M, S, RHO) == pytest.approx(2 * M * G / (RHO * S * V * V))


def test_the_feedback_removes_a_lift_bias_and_holds_when_not_in_control():
    cfg = _cfg()["setpoint"]["pitch"]["feedback"]
    fb = LiftFeedback(cfg)
    V, target, alpha = 16.0, 1.3, 0.15
    # a plant that flies CL 0.25 below what the angle of attack asks (sideslip the geometry misses)
    t = 0.0
    for _ in range(1500):  # 30 s at 50 Hz
        flown = target - 0.25 + 5.5 * fb.correction
        az = -0.5 * RHO * V * V * S * flown / M
        fb.update(t, V, 0.0, az, 0.0, target)
        t += 0.02
    assert abs(fb.error) < 0.01 and math.degrees(fb.correction) == pytest.approx(math.degrees(0.25 / 5.5), abs=0.2)
    held = fb.integral
    for _ in range(100):  # not in the companion's hands (LOITER): the integral holds
        fb.update(t, V, 0.0, -G, 0.0, target, active=False)
        t += 0.02
    assert fb.integral == held
    for _ in range(100):  # no accelerometer: nothing moves
        fb.update(t, V, math.nan, math.nan, 0.0, target)
        t += 0.02
    assert fb.integral == held
    fb.reset()  # a telemetry gap: the filter restarts, what was learned stays
    assert fb.integral == held and math.isnan(fb.CL_filtered)
    # the pitch setpoint at its upper limit: no more winding up that way
    for _ in range(100):
        fb.update(t, V, 0.0, -G, 0.0, 3.0, clipped=1)
        t += 0.02
    assert fb.integral == held


def test_the_correction_is_bounded():
    fb = LiftFeedback(_cfg(max_deg=5.0)["setpoint"]["pitch"]["feedback"])
    for k in range(5000):
        fb.update(0.02 * k, 16.0, 0.0, -G, 0.0, 3.0)
    assert math.degrees(fb.correction) == pytest.approx(5.0)


def test_off_by_default_and_the_imu_streams_only_when_on():
    for preset in ("soar", "soar-loiter-real-sensors"):
        assert load_config(preset=preset)["setpoint"]["pitch"]["feedback"]["enabled"] is False
    assert loop_from_config(load_config(preset="soar")).lift is None
    assert loop_from_config(_cfg()).lift is not None
    assert OPTIONAL_STREAMS["SCALED_IMU"][0] == mavlink.MAVLINK_MSG_ID_SCALED_IMU


def test_scaled_imu_reaches_the_sample():
    mav = mavlink.MAVLink(None)
    asm = TelemetryAssembler(0.2, need_wind=False)
    asm.on_message(mav.vfr_hud_encode(16.0, 16.0, 0, 0, 0.0, 0.0))
    asm.on_message(mav.global_position_int_encode(1000, 0, 0, 10000, 10000, 0, 0, 0, 0))
    asm.on_message(mav.scaled_imu_encode(1000, 100, 0, -1200, 0, 0, 0, 0, 0, 0))
    frame = asm.on_message(mav.attitude_encode(1000, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0))
    s = frame.sample
    assert s.accel_x == pytest.approx(0.1 * G) and s.accel_z == pytest.approx(-1.2 * G)
    # stale (older than max_age_s): not measured, and the sample is still flown
    frame = asm.on_message(mav.attitude_encode(1300, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0))
    assert frame.kind in ("sample", "dropped")


def test_the_loop_steps_the_feedback_on_each_sample_and_keeps_the_setpoint_in_its_limits():
    cfg = _cfg()
    loop = loop_from_config(cfg)
    for k in range(200):  # flown CL far below the target: the correction grows, the pitch with it
        s = Telemetry(t=0.02 * k, V=16.0, z=10.0, gamma=0.0, psi=0.0, phi=0.5, wind=7.8, wind_speed=7.8,
                      wind_from=0.0, v_north=8.0, v_east=0.0, accel_x=0.0, accel_z=-0.5 * G)
        sp = loop.fly(s)
    assert loop.lift.correction > 0.0 and math.isfinite(loop.CL_target)
    assert math.radians(-40.0) <= sp.pitch <= math.radians(40.0)
