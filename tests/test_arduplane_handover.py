"""The hand-over as in the field (issue 24): ArduPlane flies its own LOITER, the companion takes GUIDED
once the vehicle is low enough (``link.guided_below_m``) and hands it back when it stops
(``link.mode_at_exit``); the run report lists the mode changes from gcs.tlog's HEARTBEATs.

Fast parts in-process; the flight needs the ArduPlane binary (skips without it, saying why):
released 35 m up into LOITER, GUIDED at 26 m, 8 s of the loiter law, back to LOITER, about 15 s.
"""

from __future__ import annotations

import pytest

from companion.config import load_config
from companion.schema import ConfigError
from sitl.run.scenario import load_scenario, parse_scenario, scenario_file_data


def test_the_hand_over_keys_are_checked():
    cfg = load_config(None, "soar-loiter-real-sensors", {"link": {"guided_below_m": 12.5, "mode_at_exit": "loiter"}})
    assert cfg["link"]["guided_below_m"] == 12.5 and cfg["link"]["mode_at_exit"] == "LOITER"
    assert load_config(None, "soar-loiter-real-sensors")["link"]["guided_below_m"] is None  # default: at once
    with pytest.raises(ConfigError, match="link.guided_below_m"):
        load_config(None, "soar-loiter-real-sensors", {"link": {"guided_below_m": -1.0}})
    s = load_scenario("arduplane-json-handover-loiter")
    assert s.vehicle["release_mode"] == "LOITER" and s.initial.z == 40.0
    data = scenario_file_data("arduplane-json-handover-loiter")
    data["vehicle"]["release_mode"] = "HOVERING"
    with pytest.raises(ConfigError, match="vehicle.release_mode"):
        parse_scenario(data, "x", "x.yaml")


def test_mode_changes_come_from_the_heartbeats():
    from companion.link import mavlink
    from sitl.run.arduplane_check import mode_changes

    mav = mavlink.MAVLink(None)

    def hb(mode):
        return mav.heartbeat_encode(mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, mode, 0)

    gcs_hb = mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    att = mav.attitude_encode(12500, 0, 0, 0, 0, 0, 0)
    out = mode_changes([hb(12), att, hb(12), gcs_hb, hb(15), hb(15), hb(12)])
    assert [(m["t"], m["mode"]) for m in out] == [(None, "LOITER"), (12.5, "GUIDED"), (12.5, "LOITER")]


def test_the_companion_takes_over_from_arduplanes_loiter_and_hands_back(arduplane_binary, run_scenario):
    """Real ArduPlane + JSON albatross + companion (about 15 s): LOITER -> GUIDED below 26 m -> LOITER."""
    scenario = scenario_file_data("arduplane-json-handover-loiter")
    scenario["initial"]["z"] = 35.0
    scenario["companion"]["config"]["link"]["guided_below_m"] = 26.0
    # capped at 3x real time: ArduPlane loiters while the companion starts (1-2 s of wall time), so
    # the glider is still above 26 m when it does (uncapped the pair runs 20-26x without it)
    scenario["vehicle"]["speedup"] = 3.0
    done, report, out = run_scenario(scenario, "--duration", "8", name="handover")
    assert report["error"] is None, (done.stdout, done.stderr, report["error"])
    modes = [m["mode"] for m in report["link"]["modes"]]
    assert modes[-3:] == ["LOITER", "GUIDED", "LOITER"], modes
    t_guided, t_back = (m["t"] for m in report["link"]["modes"][-2:])
    summary = report["companion_summary"]
    # GUIDED came when the loiter had glided down to 26 m; the 8 s of the flight count from it
    assert 24.5 <= summary["control_from_z_m"] <= 26.0, summary["control_from_z_m"]
    assert 7.5 <= t_back - t_guided <= 9.5, (t_guided, t_back)
    assert summary["mode_at_exit"] == {"mode": "LOITER", "result": 0}
    log = (out / "companion.log").read_text()
    assert "hand-over: the vehicle flies LOITER until it is at or below 26 m" in log
    assert "from the flown bank" in log  # the envelope slewed from the loiter's bank
    assert "modes " in done.stdout and "LOITER > GUIDED > LOITER" in done.stdout, done.stdout
