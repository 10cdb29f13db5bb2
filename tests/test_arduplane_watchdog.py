"""The watchdog on the autopilot (issue 24 item 4): sitl/arduplane/scripts/companion_watchdog.lua in real
ArduPlane SITL. When the companion's SET_ATTITUDE_TARGETs stop in GUIDED for CWD_TIMEOUT (0.3 s),
ArduPlane goes to CWD_MODE (FBWA) instead of flying the last setpoint for its fixed 3 s GUIDED
timeout; it hands back to GUIDED when setpoints come again. Also the sensors' plumbing
(``vehicle.sensors: realistic``): the IMU noise on the JSON answers.

The flight needs the binary (skips without it): a companion killed 6 s into the flight and
restarted, the pair capped at 2x real time, about 20 s of wall time."""

from __future__ import annotations

import json
import math

import pytest

from companion.schema import ConfigError
from sitl.run import arduplane as ap
from sitl.run.scenario import load_scenario, parse_scenario, scenario_file_data


def test_the_watchdog_and_sensor_keys_and_files(tmp_path):
    s = load_scenario("arduplane-json-watchdog-restart")
    assert s.vehicle["watchdog"] == {"enabled": True, "timeout_s": 0.3, "mode": "FBWA", "resume": 5}
    assert s.vehicle["sensors"] == "ideal" and s.vehicle["speedup"] == 1.0
    assert ap.watchdog_params(s.vehicle["watchdog"]) == {"CWD_ENABLE": 1.0, "CWD_TIMEOUT": 0.3, "CWD_MODE": 5.0,
                                                         "CWD_RESUME": 5.0}
    data = scenario_file_data("arduplane-json-watchdog-restart")
    data["vehicle"]["watchdog"]["mode"] = "WINGSLEVEL"
    with pytest.raises(ConfigError, match="vehicle.watchdog.mode"):
        parse_scenario(data, "x", "x.yaml")
    parm = ap.install_watchdog(tmp_path)
    assert (tmp_path / "scripts" / "companion_watchdog.lua").read_text() == ap.WATCHDOG_LUA.read_text()
    assert "SCR_ENABLE 1" in parm.read_text()
    text = ap.SENSORS_PARM.read_text()
    for name in ("SIM_ACC1_BIAS_Z", "SIM_GYR1_BIAS_X", "SIM_BARO_RND", "SIM_ARSPD_RND", "SIM_GPS1_NOISE"):
        assert f"\n{name} " in text, name


def test_the_json_answers_carry_the_imu_noise():
    from sitl.bridge.config import load_config
    from sitl.bridge.json_loop import build
    from sitl.bridge.json_physics import ServoFrame

    def accel_z(noise):
        config = load_config(None, "jsbsim", "logistic")
        config["initial"] = {"x": 0.0, "y": 0.0, "z": 30.0, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}
        config["json"] = dict(config["json"], tow_s=0.0, imu_noise=dict(noise, seed=3))
        physics = build(config, "logistic")
        try:
            return [json.loads(physics.answer(ServoFrame(400, k, (1500,) * 16)))["imu"]["accel_body"][2]
                    for k in range(400)]
        finally:
            physics.close()

    quiet = accel_z({"accel_mps2": 0.0, "gyro_dps": 0.0})
    noisy = accel_z({"accel_mps2": 0.5, "gyro_dps": 0.5})
    diff = [a - b for a, b in zip(noisy, quiet)]
    sd = math.sqrt(sum(d * d for d in diff) / len(diff))
    assert 0.4 < sd < 0.6, sd


def test_the_watchdog_levels_the_wings_when_the_companion_dies_and_hands_back(arduplane_binary, run_scenario):
    """Real ArduPlane with the Lua script, the companion SIGKILLed 6 s into its flight and restarted."""
    from sitl.run.arduplane_check import read_messages

    scenario = scenario_file_data("arduplane-json-watchdog-restart")
    scenario["vehicle"]["speedup"] = 2.0
    scenario["duration_s"] = 14.0
    scenario["companion_restart"] = {"kill_at_s": 6.0, "restart_after_s": 0.5}
    done, report, out = run_scenario(scenario, name="watchdog")
    assert report["error"] is None, (done.stdout, done.stderr, report["error"])
    texts = [m.text for m in read_messages(out / "gcs.tlog", ("STATUSTEXT",))]
    # the script runs: its "loaded" goes out once at boot, before the GCS link may listen (missed
    # once under the full suite's load), so any of its messages counts; the trips below are its own
    assert any(t.startswith("companion watchdog:") for t in texts), texts
    modes = [(m["t"], m["mode"]) for m in report["link"]["modes"]]
    names = [name for _, name in modes]
    # GUIDED (the companion) > FBWA (the watchdog, the companion dead) > GUIDED (the new one) > FBWA
    # (the new one stops at the end without a mode_at_exit: the watchdog again)
    assert names[-4:] == ["GUIDED", "FBWA", "GUIDED", "FBWA"], modes
    # the script's own measure of the gap when it switched (it runs every 20 ms): 0.30-0.34 s
    trips = [float(t.split("for ")[1].split(" s")[0]) for t in texts if t.startswith("companion watchdog: no setpoint")]
    assert len(trips) == 2 and all(0.3 <= gap <= 0.36 for gap in trips), texts
    assert "companion watchdog: setpoints again, back to GUIDED" in texts or \
        report["companion_restart"]["restarted"], texts
    assert report["metrics"]["ditch_time"] is None
