"""The bridge's pure core: modes, parameters, commands, setpoints, stream schedule, conversions."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.bridge.config import load_config
from sitl.bridge.streams import StreamSchedule
from sitl.bridge.telemetry_out import METRES_PER_E7_DEG, Frame, encode, latlon_e7, wind_from_deg
from companion.telemetry import roll_from_quaternion
from sitl.bridge.vehicle import MODES, Vehicle, takes_roll
from sitl.plants.base import VehicleState

GCS = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)


def incoming(msg):
    """A message as the bridge's parser would hand it over (packed and decoded again)."""
    return GCS.decode(bytearray(msg.pack(GCS)))


def q_roll(roll, pitch=0.0):
    cr, sr, cp, sp = math.cos(roll / 2), math.sin(roll / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    return [cr * cp, sr * cp, cr * sp, -sr * sp]


def setpoint(roll=0.3, stamp=0, target=(1, 1), mask=0b11000110, q=None):
    return incoming(mavlink.MAVLink_set_attitude_target_message(
        stamp, *target, mask, q if q is not None else q_roll(roll), 0, 0, 0, 0))


def command(cmd, *params, target=(1, 1)):
    p = list(params) + [0.0] * (7 - len(params))
    return incoming(mavlink.MAVLink_command_long_message(*target, cmd, 0, *p))


@pytest.fixture
def vehicle():
    return Vehicle(load_config())


def acks(replies):
    return [(r.command, r.result) for r in replies if r.get_type() == "COMMAND_ACK"]


def guided(v):
    v.handle(command(mavlink.MAV_CMD_DO_SET_MODE, 1, MODES["GUIDED"]), 0)
    assert v.mode_name == "GUIDED"


# --- modes ----------------------------------------------------------------------------------------
def test_set_mode_message_and_command_are_acked_and_shown_in_heartbeat(vehicle):
    assert vehicle.mode_name == "FBWA"
    replies = vehicle.handle(incoming(mavlink.MAVLink_set_mode_message(1, 1, MODES["GUIDED"])), 0)
    assert acks(replies) == [(mavlink.MAVLINK_MSG_ID_SET_MODE, mavlink.MAV_RESULT_ACCEPTED)]
    hb = [r for r in replies if r.get_type() == "HEARTBEAT"][0]
    assert hb.custom_mode == 15 and hb.base_mode & mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
    assert hb.type == mavlink.MAV_TYPE_FIXED_WING and hb.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
    replies = vehicle.handle(command(mavlink.MAV_CMD_DO_SET_MODE, 1, MODES["MANUAL"]), 0)
    assert acks(replies) == [(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_RESULT_ACCEPTED)]
    assert vehicle.mode_name == "MANUAL"
    # an unknown mode fails, a request without the custom-mode flag is unsupported; mode unchanged
    assert acks(vehicle.handle(command(mavlink.MAV_CMD_DO_SET_MODE, 1, 99), 0))[0][1] == mavlink.MAV_RESULT_FAILED
    assert acks(vehicle.handle(command(mavlink.MAV_CMD_DO_SET_MODE, 0, 5), 0))[0][1] == mavlink.MAV_RESULT_UNSUPPORTED
    assert vehicle.mode_name == "MANUAL"


# --- setpoints --------------------------------------------------------------------------------------
def test_setpoint_only_in_guided_roll_from_quaternion_clamped(vehicle):
    vehicle.handle(setpoint(0.4, stamp=100), 100)
    assert vehicle.bank_command(100) == 0.0  # FBWA: wings level, the content ignored
    assert vehicle.latest_setpoint_stamp_ms == 100 and vehicle.setpoints_outside_guided == 1
    guided(vehicle)
    vehicle.handle(setpoint(0.4, stamp=120, q=q_roll(0.4, pitch=0.2)), 120)  # pitch ignored
    assert vehicle.bank_command(120) == pytest.approx(0.4, abs=1e-6)
    vehicle.handle(setpoint(math.radians(85), stamp=140), 140)
    assert math.degrees(vehicle.bank_command(140)) == pytest.approx(80.0)  # ROLL_LIMIT_DEG
    vehicle.params.set("ROLL_LIMIT_DEG", 30.0)
    assert math.degrees(vehicle.bank_command(140)) == pytest.approx(30.0)
    vehicle.handle(setpoint(-1.2, stamp=160), 160)
    assert math.degrees(vehicle.bank_command(160)) == pytest.approx(-30.0)


def test_wings_level_after_guided_timeout(vehicle):
    guided(vehicle)
    vehicle.handle(setpoint(0.5, stamp=1000), 1000)
    assert vehicle.bank_command(3999) == pytest.approx(0.5, abs=1e-6)
    assert vehicle.bank_command(4000) == 0.0  # 3 s GUIDED_TIMEOUT
    vehicle.params.set("GUIDED_TIMEOUT", 10.0)
    assert vehicle.bank_command(4000) == pytest.approx(0.5, abs=1e-6)


def test_type_mask_as_arduplane_reads_it():
    assert takes_roll(0b11000110)  # the project's setpoint: roll only
    assert takes_roll(0)  # full attitude
    assert not takes_roll(0b10000001)  # attitude and roll rate ignored
    assert roll_from_quaternion(*q_roll(0.7, 0.3)) == pytest.approx(0.7)


def test_bad_setpoints_dropped_and_counted(vehicle):
    guided(vehicle)
    vehicle.handle(setpoint(0.2, stamp=10), 10)
    for q in ([math.nan, 0, 0, 0], [2.0, 0, 0, 0], [0, 0, 0, 0], [math.inf, 1, 0, 0]):
        vehicle.handle(setpoint(q=q, stamp=20), 20)
    vehicle.handle(setpoint(0.9, stamp=30, target=(2, 1)), 30)
    vehicle.handle(setpoint(0.9, stamp=30, target=(1, 5)), 30)
    assert vehicle.dropped["bad_quaternion"] == 4 and vehicle.dropped["wrong_target"] == 2
    assert vehicle.bank_command(30) == pytest.approx(0.2, abs=1e-6)  # the good one still flies
    assert vehicle.latest_setpoint_stamp_ms == 10  # dropped setpoints release no lockstep frame
    # within tolerance (0.01) a slightly non-unit quaternion is normalised and taken
    q = [1.005 * c for c in q_roll(0.3)]
    vehicle.handle(setpoint(q=q, stamp=40), 40)
    assert vehicle.bank_command(40) == pytest.approx(0.3, abs=1e-6)


def test_garbage_messages_counted(vehicle):
    vehicle.handle(mavlink.MAVLink_bad_data(b"\x01\x02", "Bad prefix"), 0)
    vehicle.handle(mavlink.MAVLink_unknown(4242, b"xx"), 0)
    vehicle.handle(incoming(mavlink.MAVLink_vibration_message(0, 0, 0, 0, 0, 0, 0)), 0)
    assert (vehicle.dropped["bad_data"], vehicle.dropped["unknown_message"],
            vehicle.dropped["unhandled_message"]) == (1, 1, 1)


# --- commands ------------------------------------------------------------------------------------
def test_every_command_acked_unsupported_ones_unsupported(vehicle):
    for cmd in (mavlink.MAV_CMD_NAV_TAKEOFF, mavlink.MAV_CMD_DO_REPOSITION, 31337):
        assert acks(vehicle.handle(command(cmd), 0)) == [(cmd, mavlink.MAV_RESULT_UNSUPPORTED)]
    as_int = incoming(mavlink.MAVLink_command_int_message(1, 1, 0, mavlink.MAV_CMD_DO_SET_MODE, 0, 0,
                                                          1, MODES["GUIDED"], 0, 0, 0, 0, 0))
    assert acks(vehicle.handle(as_int, 0)) == [(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_RESULT_ACCEPTED)]
    assert vehicle.mode_name == "GUIDED"
    assert vehicle.handle(command(mavlink.MAV_CMD_DO_SET_MODE, 1, 5, target=(7, 1)), 0) == []
    assert vehicle.dropped["wrong_target"] == 1


def test_nan_and_huge_command_params_are_answered_never_fatal(vehicle):
    from sitl.bridge.commands import COMMANDS

    for cmd in COMMANDS:
        for value in (math.nan, math.inf, -1e30, 1e30):
            replies = vehicle.handle(command(cmd, value, value, value), 0)
            assert [c for c, _ in acks(replies)] == [cmd]
    assert vehicle.mode_name == "FBWA" and vehicle.dropped_total == 0
    assert vehicle.handle(incoming(mavlink.MAVLink_request_data_stream_message(1, 1, 0, 65535, 1)), 0) == []
    assert vehicle.params.value("SR0_EXTRA1") == 50  # clamped like ArduPilot's SR0 range


def test_message_intervals(vehicle):
    s = vehicle.streams
    assert s.interval_us("ATTITUDE") == pytest.approx(1e5)  # SR0_EXTRA1 = 10 Hz
    vehicle.handle(command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 30, 20000), 0)
    assert s.achieved_interval_us("ATTITUDE") == pytest.approx(20000)
    replies = vehicle.handle(command(mavlink.MAV_CMD_GET_MESSAGE_INTERVAL, 30), 0)
    assert [r.interval_us for r in replies if r.get_type() == "MESSAGE_INTERVAL"] == [20000]
    vehicle.handle(command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 168, -1), 0)
    assert s.achieved_interval_us("WIND") == -1
    vehicle.handle(command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 168, 0), 0)
    assert s.achieved_interval_us("WIND") == pytest.approx(5e5)  # back to SR0_EXTRA3 = 2 Hz
    r = acks(vehicle.handle(command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 9999, 1000), 0))
    assert r == [(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, mavlink.MAV_RESULT_FAILED)]
    # REQUEST_DATA_STREAM sets the group rate and its SR0_* parameter
    vehicle.handle(incoming(mavlink.MAVLink_request_data_stream_message(1, 1, 11, 25, 1)), 0)
    assert vehicle.params.value("SR0_EXTRA2") == 25 and s.achieved_interval_us("VFR_HUD") == pytest.approx(40000)


def test_stream_schedule_orders_attitude_last_and_keeps_rates():
    s = StreamSchedule(50, 1, {"EXT_STAT": 2, "POSITION": 10, "EXTRA1": 50, "EXTRA2": 25, "EXTRA3": 0})
    ticks = [s.due(k) for k in range(100)]  # 2 s
    assert all(t[-1] == "ATTITUDE" for t in ticks)
    count = lambda name: sum(name in t for t in ticks)  # noqa: E731
    assert (count("ATTITUDE"), count("VFR_HUD"), count("GLOBAL_POSITION_INT"), count("HEARTBEAT"),
            count("SYS_STATUS"), count("WIND")) == (100, 50, 20, 2, 4, 0)


def test_home_position_both_ways(vehicle):
    for msg in (command(mavlink.MAV_CMD_GET_HOME_POSITION),
                command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_HOME_POSITION)):
        replies = vehicle.handle(msg, 0)
        home = [r for r in replies if r.get_type() == "HOME_POSITION"][0]
        assert (home.latitude, home.longitude, home.altitude) == (-540000000, -380500000, 0)
        assert acks(replies)[0][1] == mavlink.MAV_RESULT_ACCEPTED


# --- parameters -----------------------------------------------------------------------------------
def test_params_list_read_set(vehicle):
    values = vehicle.handle(incoming(mavlink.MAVLink_param_request_list_message(1, 1)), 0)
    names = [v.param_id for v in values]
    assert {"ROLL_LIMIT_DEG", "GUIDED_TIMEOUT", "SYSID_THISMAV", "SR0_EXTRA1"} <= set(names)
    assert all(v.param_count == len(values) for v in values) and [v.param_index for v in values] == list(range(len(values)))
    read = vehicle.handle(incoming(mavlink.MAVLink_param_request_read_message(1, 1, b"GUIDED_TIMEOUT", -1)), 0)
    assert read[0].param_value == 3.0
    done = vehicle.handle(incoming(mavlink.MAVLink_param_set_message(1, 1, b"ROLL_LIMIT_DEG", 55.0,
                                                                     mavlink.MAV_PARAM_TYPE_REAL32)), 0)
    assert done[0].param_value == 55.0 and vehicle.params.value("ROLL_LIMIT_DEG") == 55.0
    # out of range, read-only, unknown: refused, counted; the value in force is echoed back
    bad = vehicle.handle(incoming(mavlink.MAVLink_param_set_message(1, 1, b"ROLL_LIMIT_DEG", 400.0, 9)), 0)
    assert bad[0].param_value == 55.0
    ro = vehicle.handle(incoming(mavlink.MAVLink_param_set_message(1, 1, b"SYSID_THISMAV", 7.0, 4)), 0)
    assert ro[0].param_value == 1.0
    assert vehicle.handle(incoming(mavlink.MAVLink_param_set_message(1, 1, b"NO_SUCH", 1.0, 9)), 0) == []
    assert vehicle.dropped["bad_param"] == 3


# --- conversions -------------------------------------------------------------------------------------
def _state(**kw):
    base = dict(t=1.0, x=100.0, y=-50.0, z=12.345, V=15.0, gamma=0.1, psi=0.3, roll=0.4, pitch=0.1,
                yaw=math.pi / 2 - 0.3, p=0.01, q=0.02, r=0.03, v_north=3.0, v_east=14.0, v_down=-1.5,
                wind_north=-7.0, wind_east=0.0, alpha=math.nan, CL=1.5, load_factor=1.2)
    base.update(kw)
    return VehicleState(**base)


def test_conversions_units_and_frames(vehicle):
    guided(vehicle)
    vehicle.handle(setpoint(0.25), 0)
    vehicle.bank_command(0)
    f = Frame(1000, _state(), vehicle, 0)
    gpi = encode("GLOBAL_POSITION_INT", f)
    assert (gpi.relative_alt, gpi.alt, gpi.vx, gpi.vy, gpi.vz) == (12345, 12345, 300, 1400, -150)
    assert (gpi.lat + 540000000) * METRES_PER_E7_DEG == pytest.approx(-50.0, abs=0.01)
    assert (gpi.lon + 380500000) * METRES_PER_E7_DEG * math.cos(math.radians(-54)) == pytest.approx(100.0, abs=0.01)
    lpn = encode("LOCAL_POSITION_NED", f)
    assert (lpn.x, lpn.y, lpn.z, lpn.vz) == pytest.approx((-50.0, 100.0, -12.345, -1.5))
    att = encode("ATTITUDE", f)
    assert (att.roll, att.yaw, att.time_boot_ms) == (0.4, pytest.approx(math.pi / 2 - 0.3), 1000)
    hud = encode("VFR_HUD", f)
    assert (hud.airspeed, hud.climb, hud.alt) == (15.0, 1.5, 12.345)
    assert hud.heading == round(math.degrees(math.pi / 2 - 0.3))
    wind = encode("WIND", f)
    assert (wind.direction, wind.speed) == (0.0, 7.0)  # from the North
    assert encode("NAV_CONTROLLER_OUTPUT", f).nav_roll == pytest.approx(math.degrees(0.25))
    # yaw > pi is reported in (-pi, pi]; a westward heading is 270 deg
    west = Frame(0, _state(yaw=1.5 * math.pi), vehicle, 0)
    assert encode("ATTITUDE", west).yaw == pytest.approx(-math.pi / 2)
    assert encode("VFR_HUD", west).heading == 270
    assert wind_from_deg(0.0, -5.0) == pytest.approx(90.0)  # blowing to the West: from the East
    assert latlon_e7(0, 0, -54.0, -38.05) == (-540000000, -380500000)


def test_fast_packer_writes_what_pymavlink_writes(vehicle):
    from sitl.bridge.fastpack import FastPacker
    from sitl.bridge.streams import STREAMED

    reference = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    fast_mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    fast = FastPacker(fast_mav)
    guided(vehicle)
    frames = [Frame(1234, _state(), vehicle, 10**15), Frame(0, _state(roll=0.0, p=0.0, q=0.0, r=0.0, yaw=0.0,
                                                                           v_north=0.0, v_east=0.0, v_down=0.0), vehicle, 0)]
    for _ in range(130):  # past a sequence-number wrap
        for f in frames:
            for name in STREAMED:
                msg = encode(name, f)
                assert fast.pack(msg) == msg.pack(reference), name
                reference.seq = (reference.seq + 1) % 256
    # arrays (HOME_POSITION.q) are not for the fast path
    assert fast.pack(mavlink.MAVLink_home_position_message(1, 2, 3, 0, 0, 0, [1, 0, 0, 0], 0, 0, 0, 0)) is None
