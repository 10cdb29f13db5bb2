"""The bridge's JSON physics mode: the JSBSim albatross answering servo frames (fast, in-process), and
real ArduPlane flying it through ArduPilot's JSON backend (needs the binary; skips without it).

The live flight boots the pair (``sitl.run.arduplane_json.Pair``: ArduPlane with
albatross.parm, the bridge with ``--json``), arms on the tow, releases, switches to GUIDED,
holds wings level 2 s and commands a 30 deg bank for 4 s: about 15-20 s of wall time.
"""

from __future__ import annotations

import math

import pytest

from sitl.bridge.config import load_config
from sitl.bridge.json_loop import JsonPhysics, SurfaceMap, build, gravity_specific_force, trim_CL
from sitl.bridge.json_physics import ServoFrame
from sitl.plants.point_mass import GliderParams
from test_arduplane import assert_esc_kept_the_stream_rate

NEUTRAL = (1500,) * 16


def frame(count: int, pwm=NEUTRAL, rate: int = 400) -> ServoFrame:
    return ServoFrame(rate, count, tuple(pwm))


def test_servo_pwm_maps_to_the_models_surfaces_with_its_signs():
    config = load_config(None, "jsbsim")
    surfaces = SurfaceMap.from_config(config["json"]["surfaces"])
    pwm = list(NEUTRAL)
    pwm[0], pwm[1], pwm[2], pwm[3] = 2000, 2000, 1000, 1250  # aileron, elevator, throttle, rudder
    aileron, elevator, rudder = surfaces(tuple(pwm))
    # ArduPlane's right roll is the model's aileron > 0; its nose-up elevator the model's TE up (< 0);
    # its rudder towards nose-right the model's rudder < 0 (TE right)
    assert aileron == pytest.approx(math.radians(20))
    assert elevator == pytest.approx(-math.radians(20))
    assert rudder == pytest.approx(0.5 * math.radians(35))
    assert surfaces(NEUTRAL) == (0.0, 0.0, 0.0)


def test_trim_lift_coefficient_and_the_accelerometer_at_rest():
    p = GliderParams()
    CL = trim_CL(16.0)
    assert 0.5 * p.rho * 16.0 ** 2 * p.wing_area * CL == pytest.approx(p.mass * p.g)
    ax, ay, az = gravity_specific_force(0.0, math.radians(4.0))
    assert az == pytest.approx(-9.80665 * math.cos(math.radians(4.0))) and ax > 0 and ay == 0.0


def _physics(tow_s: float) -> JsonPhysics:
    config = load_config(None, "jsbsim", "logistic")
    config["initial"] = {"x": 0.0, "y": 0.0, "z": 30.0, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}
    config["json"] = dict(config["json"], tow_s=tow_s)
    return build(config, "logistic")


def test_tow_then_free_flight_answers_one_step_per_new_frame():
    import json

    physics = _physics(tow_s=0.05)
    try:
        first = json.loads(physics.answer(frame(0)))
        assert first["timestamp"] == pytest.approx(0.0025) and physics.towing
        assert first["position"][2] == pytest.approx(-30.0)
        assert first["imu"]["gyro"] == [0.0, 0.0, 0.0] and first["imu"]["accel_body"][2] < -9.7
        assert first["airspeed"] == pytest.approx(16.0)
        # heading North into the 7.8 m/s wind from the North: 8.2 m/s over the ground
        assert first["velocity"][0] == pytest.approx(16.0 - 7.8, abs=0.01)
        assert physics.answer(frame(0)) == physics.answer(frame(0)) and physics.repeats == 2
        stamps = [json.loads(physics.answer(frame(k)))["timestamp"] for k in range(1, 200)]
        assert not physics.towing and physics.released_at == pytest.approx(0.05)
        assert all(b - a == pytest.approx(0.0025) for a, b in zip(stamps, stamps[1:]))
        state = json.loads(physics._last_answer)
        # free flight, surfaces neutral (the model's neutral elevator trims CL 1.5: it pulls up):
        # the accelerometer reads the lift, the load factor JSBSim's CL gives
        nz = physics.plant.state().load_factor
        assert nz > 1.1 and state["imu"]["accel_body"][2] == pytest.approx(-nz * 9.81, rel=0.05)
        assert state["position"][0] > first["position"][0]
        truth = physics.truth()
        assert 29.0 < truth["z_m"] < 31.0 and truth["wind_north"] == pytest.approx(-7.8, abs=0.01)
    finally:
        physics.close()


def test_a_bad_json_config_exits_2_naming_the_key(run_cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("json: {surfaces: {aileron: {channel: 0}}}\n")
    done = run_cli("sitl", "bridge", "--json", "--plant", "jsbsim", "--config", bad, timeout=60)
    assert done.returncode == 2 and "json.surfaces.aileron.channel" in done.stderr, done.stderr
    done = run_cli("sitl", "bridge", "--json", "--plant", "point-mass", timeout=60)
    assert done.returncode == 2 and "--plant" in done.stderr
    other = tmp_path / "ds3m.yaml"
    other.write_text("plant: {aircraft: ds3m}\n")  # ArduPlane's parameters are the albatross's
    done = run_cli("sitl", "bridge", "--json", "--plant", "jsbsim", "--config", other, timeout=60)
    assert done.returncode == 2 and "plant.aircraft" in done.stderr, done.stderr


def test_arduplane_flies_the_json_albatross_and_follows_a_bank_step(arduplane_binary, tmp_path):
    """Real ArduPlane + JSON bridge, about 15-20 s of wall time."""
    from sitl.run.arduplane_check import read_messages
    from sitl.run.arduplane_json import Pair, clock_offset, read_truth, rise_time

    cfg = {"initial": {"x": 0.0, "y": 0.0, "z": 30.0, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}}
    pair = Pair(tmp_path / "pair", cfg, binary=str(arduplane_binary))
    try:
        pair.start(timeout_s=25.0)
        v0 = pair.recorder.vehicle_ms / 1000.0
        pair.wait_vehicle_s(2.0, lambda: pair.send_roll(0.0))
        t_step = pair.recorder.vehicle_ms / 1000.0
        pair.wait_vehicle_s(4.0, lambda: pair.send_roll(math.radians(30.0)))
    finally:
        summary = pair.stop()
    assert "released" in " ".join(pair.notes) and "end=stopped" in summary, (pair.notes, summary)
    # how fast the pair runs is a benchmark's figure (bench_arduplane_json: >= 2x), not this test's
    attitude = [m for m in read_messages(pair.workdir / "gcs.tlog", ("ATTITUDE",)) if m.time_boot_ms / 1e3 > v0]
    vt = [m.time_boot_ms / 1000.0 for m in attitude]
    roll = [m.roll for m in attitude]
    truth = read_truth(pair.truth_csv)
    # ArduPlane's attitude is the physics' (its clock is the physics' timestamps)
    offset, error = clock_offset(vt, roll, truth["t"], truth["roll"], search_s=2.0)
    assert abs(offset) < 0.1 and math.degrees(error) < 2.0, (offset, math.degrees(error))
    from sitl.run.arduplane_json import interp

    pitch_error = sum(abs(interp(truth["t"], truth["pitch"], t + offset) - m.pitch)
                      for t, m in zip(vt, attitude)) / len(attitude)
    assert math.degrees(pitch_error) < 2.0, math.degrees(pitch_error)  # no trim offset in the telemetry
    # the commanded bank is followed, fast, and the glider stays in the air
    rise = rise_time([t - offset for t in truth["t"]], truth["roll"], t_step, 0.0, math.radians(30.0))
    assert rise is not None and rise <= 1.0, rise
    final = [r for t, r in zip(vt, roll) if t > t_step + 2.0]
    assert final and all(abs(math.degrees(r) - 30.0) < 5.0 for r in final), [math.degrees(r) for r in final]
    free = [z for z, towing in zip(truth["z_m"], truth["towing"]) if not towing]
    assert free and min(free) > 15.0, min(free)
    # the rudder mix keeps the turn coordinated (KFF_RDDRMIX 1.0: mean |beta| about 2.5 deg in S-turns)
    beta = [abs(b) for t, b in zip(truth["t"], truth["beta"]) if t - offset >= t_step]
    assert math.degrees(sum(beta) / len(beta)) < 6.0


def test_json_scenario_names_the_model_and_flies_the_jsbsim_plant():
    from companion.schema import ConfigError
    from sitl.run.scenario import load_scenario, parse_scenario

    s = load_scenario("arduplane-json-case1-esc2")
    assert s.vehicle["kind"] == "arduplane" and s.vehicle["model"] == "json" and s.plant == "jsbsim"
    with pytest.raises(ConfigError, match="plant"):
        parse_scenario({"case": 1, "plant": "point-mass", "vehicle": {"kind": "arduplane", "model": "json"},
                        "companion": {"preset": "case1-esc2"}, "duration_s": 1.0}, "x", "x.yaml")


def test_sitl_run_flies_the_companion_on_arduplane_on_the_json_albatross(arduplane_binary, run_cli, tmp_path):
    """``sitl run`` end to end (about 10 s): bridge --json + ArduPlane + companion on SERIAL1."""
    import json

    out = tmp_path / "run"
    done = run_cli("sitl", "run", "arduplane-json-case1-esc2", "--out", out, "--duration", "6", "--no-figures",
                   timeout=120)
    report = json.loads((out / "report.json").read_text())
    assert done.returncode == 0, (done.stdout, done.stderr, report.get("error"))
    assert "arduplane: released" in report["link"]["bring_up"]
    assert "home at sea level" in report["link"]["bring_up"]
    companion_log = (out / "companion.log").read_text()
    assert "streams at 50 Hz by SET_MESSAGE_INTERVAL" in companion_log
    assert_esc_kept_the_stream_rate(report["companion_summary"])
    # heights from ArduPlane's telemetry (home at sea level) are the physics' own: above the sea,
    # below the tow, and the lowest as the JSON peer's truth has it (where the 6 s of flight fall
    # after the release varies from run to run, so the heights themselves do: 9-17 m lowest seen)
    lo, hi = report["metrics"]["z_range"]
    truth_lowest = report["truth"]["z_min_m"]
    assert 0.0 < lo < hi < 32.0 and abs(lo - truth_lowest) < 1.5, (lo, hi, truth_lowest)
    bridge = (out / "bridge.log").read_text()
    assert "bridge summary: mode=json" in bridge and "lost=0" in bridge


@pytest.mark.parametrize("channel, rate", [(0, "p"), (1, "q"), (3, "r")])
def test_arduplanes_positive_outputs_turn_the_model_its_way(channel, rate):
    """SERVO1/2/4 above trim (ArduPlane's roll right, nose up, nose right): the JSBSim model's body
    rate p, q, r grows against a flight with the surfaces neutral."""
    deflected = list(NEUTRAL)
    deflected[channel] = 1800
    rates = []
    for pwm in (NEUTRAL, tuple(deflected)):
        physics = _physics(tow_s=0.0)
        try:
            for k in range(120):  # 0.3 s, the deflection from 0.15 s on
                physics.answer(frame(k, pwm if k >= 60 else NEUTRAL))
            rates.append(physics.truth()[rate])
        finally:
            physics.close()
    assert rates[1] > rates[0] + 0.05, (rate, rates)


def test_arduplane_follows_the_companions_pitch_setpoint(arduplane_binary, tmp_path):
    """The roll-and-pitch SET_ATTITUDE_TARGET of ``setpoint.pitch`` (companion/pitch.py): ArduPlane
    takes the pitch as its demand (nav_pitch) instead of TECS's, and the JSON albatross flies it.
    3 s at the tow's 4 deg (the release's pitch dip settles), then +9 and -3 deg for 4 s each
    (measured: 7.1 and -2.5 deg over the last second: ArduPlane's pitch loop closes the last
    degrees slowly). About 8 s of wall time."""
    from sitl.run.arduplane_check import read_messages, stamped
    from sitl.run.arduplane_json import Pair, read_truth

    cfg = {"initial": {"x": 0.0, "y": 0.0, "z": 40.0, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}}
    pair = Pair(tmp_path / "pair", cfg, binary=str(arduplane_binary))
    steps = []
    try:
        pair.start(timeout_s=25.0)
        for pitch_deg, seconds in ((4.0, 3.0), (9.0, 4.0), (-3.0, 4.0)):
            t = pair.recorder.vehicle_ms / 1000.0
            pair.wait_vehicle_s(seconds, lambda: pair.send_roll_pitch(0.0, math.radians(pitch_deg)))
            steps.append((t, pair.recorder.vehicle_ms / 1000.0, pitch_deg))
    finally:
        pair.stop()
    msgs = stamped(read_messages(pair.workdir / "gcs.tlog", ("ATTITUDE", "NAV_CONTROLLER_OUTPUT")))
    truth = read_truth(pair.truth_csv)
    flown = {}
    for t0, t1, pitch_deg in steps:
        demand = [m.nav_pitch for t, m in msgs if m.get_type() == "NAV_CONTROLLER_OUTPUT" and t0 + 0.5 <= t <= t1]
        assert demand and all(abs(d - pitch_deg) < 0.6 for d in demand), (pitch_deg, demand)
        last = [math.degrees(p) for t, p in zip(truth["t"], truth["pitch"]) if t1 - 1.0 <= t <= t1]
        flown[pitch_deg] = sum(last) / len(last)
    assert abs(flown[9.0] - 9.0) < 3.0 and abs(flown[-3.0] + 3.0) < 3.0, flown
    assert flown[9.0] - flown[-3.0] > 8.0, flown


def test_the_loiter_law_soars_through_arduplane_for_a_minute(arduplane_binary, run_scenario):
    """The loiter law through real ArduPlane (about 35 s): a minute of its loop without touching 1 m,
    banked past ArduPlane's default 60 deg limit (the scenario raises ROLL_LIMIT_DEG to 85). Over
    300 s it stays up and energy-neutral in 4 of 4 flights (docs/arduplane.md).

    The pair is capped at 4x real time: the companion starts after the release, so ArduPlane
    flies alone for as long as the companion takes to start, in vehicle time at the pair's speed
    (uncapped, 5-10x: once, under the full suite's load, 13 s alone took the glider from 18 m
    to 6.7 m before the loop began, and it ditched)."""
    import re

    from sitl.run.scenario import scenario_file_data

    scenario = scenario_file_data("arduplane-json-soar-loiter")
    scenario["vehicle"]["speedup"] = 4.0
    done, report, out = run_scenario(scenario, "--duration", "60", name="arduplane-json-soar-loiter", timeout=240)
    assert done.returncode == 0, (done.stdout, done.stderr, report.get("failed"), report["metrics"]["z_range"])
    assert report["metrics"]["ditch_time"] is None and report["metrics"]["z_range"][0] >= 1.0
    companion_log = (out / "companion.log").read_text()
    assert len([ln for ln in companion_log.splitlines() if ln.startswith("cycle ")]) >= 5  # a loop of 9-10 s
    low, high = (float(v) for v in re.search(r"phi_sp_range=([-+\d.]+)deg\.\.([-+\d.]+)deg", companion_log).groups())
    assert low >= 0.0 and high > 60.0  # always turning left, and past the default roll limit
