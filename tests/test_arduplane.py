"""ArduPlane SITL as the vehicle of a headless run: configuration (fast) and one real GUIDED flight (slow).

The flight needs the ArduPlane binary (``arduplane_binary`` fixture: $ARDUPLANE_BINARY or
../shared/ardupilot/); it boots ArduPlane, takes off, lets the companion fly 8 s of GUIDED
and records 5 s after it: about 35-45 s of wall time, the one long test here.
"""

from __future__ import annotations

import json

import pytest

from companion.schema import ConfigError
from sitl.run import arduplane as ap
from sitl.run.arduplane_check import (attitude_rate_hz, hold_after_last_setpoint_s, interval_acks,
                                      last_setpoint, read_messages, roll_tracking_deg)
from sitl.run.scenario import load_scenario, parse_scenario

KINDS = ("ATTITUDE", "NAV_CONTROLLER_OUTPUT", "COMMAND_ACK", "SET_ATTITUDE_TARGET")


def test_binary_comes_from_the_scenario_or_the_environment(tmp_path):
    vehicle = {"kind": "arduplane", "model": "plane", "binary": None, "defaults": None, "speedup": 1.0}
    with pytest.raises(ap.NotConfigured, match="ARDUPLANE_BINARY"):
        ap.resolve_setup(vehicle, environ={})
    binary = tmp_path / "arduplane"
    binary.write_text("#!/bin/sh\n")
    binary.chmod(0o755)
    with pytest.raises(ap.NotConfigured, match="plane.parm"):
        ap.resolve_setup(vehicle, environ={ap.BINARY_ENV: str(binary)})
    (tmp_path / "mine.parm").write_text("ARMING_CHECK 0\n")
    setup = ap.resolve_setup(vehicle, environ={ap.BINARY_ENV: str(binary),
                                               ap.DEFAULTS_ENV: str(tmp_path / "mine.parm")})
    argv = ap.argv(setup, 7)
    assert argv[0] == str(binary) and argv[-2:] == ["-I", "7"]
    # the model's defaults first, then the project's overrides (SCHED_LOOP_RATE 100, ...)
    assert argv[argv.index("--defaults") + 1] == f"{tmp_path / 'mine.parm'},{ap.OVERRIDES_PARM}"
    assert "SCHED_LOOP_RATE 100" in ap.OVERRIDES_PARM.read_text()
    assert ap.ports(7) == {"gcs": 5830, "companion": 5832, "serial2": 5833, "json": 9072}


def test_scenario_names_the_vehicle_and_needs_no_plant():
    s = load_scenario("arduplane-plane-case1-esc2")
    assert s.vehicle["kind"] == "arduplane" and s.vehicle["model"] == "plane" and s.vehicle["binary"] is None
    assert load_scenario("default").vehicle["kind"] == "bridge"
    with pytest.raises(ConfigError, match="plant"):
        parse_scenario({"case": 1, "companion": {"preset": "case1-esc2"}, "duration_s": 1.0}, "x", "x.yaml")
    with pytest.raises(ConfigError, match="vehicle.kind"):
        parse_scenario({"case": 1, "plant": "point-mass", "vehicle": {"kind": "px4"},
                        "companion": {"preset": "case1-esc2"}, "duration_s": 1.0}, "x", "x.yaml")


def assert_esc_kept_the_stream_rate(summary: dict) -> None:
    """The ESC ran at the stream's rate. ArduPlane is not in lockstep with the companion, so a
    frame late on a loaded machine may cost a catch-up step (at most 2 % of the setpoints),
    but never a re-sync."""
    assert summary["esc_resyncs"] == 0 and summary["catch_up_steps"] <= 0.02 * summary["setpoints"], summary


def test_guided_flight_on_arduplane_follows_the_companion(arduplane_binary, run_cli, tmp_path):
    """Slow (~40 s): real ArduPlane SITL, built-in plane model, companion on SERIAL1."""
    out = tmp_path / "run"
    done = run_cli("sitl", "run", "arduplane-plane-case1-esc2", "--out", out, "--duration", "8",
                   "--no-figures", timeout=180)
    report = json.loads((out / "report.json").read_text())
    assert done.returncode == 0, (done.stdout, done.stderr, report.get("error"))
    assert "arduplane: airborne" in report["link"]["bring_up"]
    flight = read_messages(out / "flight.tlog", KINDS)
    # every SET_MESSAGE_INTERVAL accepted (SCHED_LOOP_RATE 100), the stream at 50 Hz
    acks = interval_acks(flight)
    assert len(acks) == 5 and set(acks) == {0}, acks
    assert attitude_rate_hz(flight) >= 45.0
    companion_log = (out / "companion.log").read_text()
    assert "streams at 50 Hz by SET_MESSAGE_INTERVAL" in companion_log
    assert_esc_kept_the_stream_rate(report["companion_summary"])
    # from 3 s on: the first two seconds hold the ESC's first step, 0 to 60 deg, which ArduPlane
    # flies at its roll-rate limit (15-16 deg mean error in that second, wherever it falls)
    error_deg, n = roll_tracking_deg(flight, skip_s=3.0)
    assert n > 200 and error_deg <= 5.0, error_deg
    # after the companion's last setpoint ArduPlane holds it for its 3 s timeout, then navigates
    t_last, roll = last_setpoint(flight)
    hold = hold_after_last_setpoint_s(read_messages(out / ap.GCS_TLOG, KINDS), t_last, roll)
    assert hold is not None and 2.7 <= hold <= 3.6, hold
