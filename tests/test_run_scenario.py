"""Scenario files: every shipped one loads; bad keys are named; the CLI exits 2 on them."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from companion.schema import ConfigError
from sitl.run.cases import load_case
from sitl.run.orchestrate import bridge_config, companion_config
from sitl.run.scenario import load_scenario, parse_scenario, shipped_names

PAPER = [f"paper-case{n}-{c}-{p}" for n in range(1, 6) for c in ("esc1", "esc2") for p in ("jsbsim", "point-mass")]

MINIMAL = {"plant": "point-mass", "wind": "logistic", "duration_s": 2.0,
           "initial": {"x": 0.0, "y": 0.0, "z": 10.0, "V": 14.0, "gamma": 0.0, "psi": 0.0},
           "companion": {"preset": "case1-esc2"}}



def test_shipped_files_by_path_or_name_and_the_cli_listing(tmp_path, monkeypatch, capsys):
    from sitl.shipped import ShippedFiles

    empty = ShippedFiles("campaign", tmp_path / "none")
    with pytest.raises(ConfigError, match=r"no shipped campaign named 'x'; shipped: \(none\)") as err:
        empty.resolve("x")
    assert err.value.key == "campaign"
    (tmp_path / "b.yaml").write_text("{}\n")
    (tmp_path / "a.yaml").write_text("{}\n")
    shipped = ShippedFiles("scenario", tmp_path)
    assert shipped.names() == ["a", "b"]
    assert shipped.resolve("a") == tmp_path / "a.yaml"
    monkeypatch.chdir(tmp_path)
    assert shipped.resolve("b.yaml") == Path("b.yaml")  # a path wins
    with pytest.raises(ConfigError, match="shipped: a, b"):
        shipped.resolve("sub/a")  # a name has no slash
    assert shipped.list_or_require(None, True, str.upper) == 0
    assert capsys.readouterr().out == "A\nB\n"
    assert shipped.list_or_require(None, False, str.upper) == 2
    assert "error: give a scenario" in capsys.readouterr().err
    assert shipped.list_or_require("a", False, str.upper) is None

def test_shipped_names_are_the_paper_scenarios_the_soaring_ones_the_faults_and_default():
    names = shipped_names()
    assert sorted(n for n in names if n.startswith("paper-")) == sorted(PAPER)
    soaring = [n for n in names if n.startswith("soar-")]
    cycle = [n for n in names if n == "cycle" or n.startswith("cycle-")]
    faults = [n for n in names if n.startswith("faults-")]
    arduplane = [n for n in names if n.startswith("arduplane-")]
    assert len(soaring) >= 9 and "default" in names and len(faults) >= 4
    assert set(names) == set(PAPER) | set(soaring) | set(cycle) | set(faults) | set(arduplane) | {"default"}
    assert all(load_scenario(n).vehicle["kind"] == "arduplane" for n in arduplane)
    for name in soaring + ["default"]:
        s = load_scenario(name)
        assert s.companion_preset in ("soar", "soar-point-mass", "soar-loiter") and s.expect in ("pass", "fail"), name
    for name in cycle:  # the model-based controller's
        s = load_scenario(name)
        assert s.companion_preset in ("cycle", "cycle-ds3m") and s.expect in ("pass", "fail"), name
    for name in faults:  # each one injects a fault
        s = load_scenario(name)
        assert s.link_faults or s.companion_restart or s.bridge_overrides.get("reboot"), name


@pytest.mark.parametrize("name", PAPER)
def test_paper_scenario_takes_wind_and_state_from_its_case(name):
    s = load_scenario(name)
    case = load_case(s.case)
    assert s.initial == case.initial
    assert s.wind_name == case.wind_name and s.wind_params == dataclasses.asdict(case.wind)
    controller = name.split("-")[2]
    assert s.companion_preset == f"case{s.case}-{controller}"
    assert s.plant == name.split("-", 3)[3]
    assert s.expect in ("pass", "fail")


def test_default_is_the_soaring_controller_on_jsbsim_in_the_logistic_shear():
    s = load_scenario("default")
    assert (s.plant, s.wind_name, s.wind_params["W0"]) == ("jsbsim", "logistic", 7.8)
    assert s.companion_preset == "soar" and s.duration_s == 300.0


def test_a_path_works_like_a_name(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(MINIMAL))
    s = load_scenario(str(path))
    assert s.name == "mine" and s.initial.z == 10.0 and s.wind_params["W0"] == 7.8


def test_initial_keys_override_the_case():
    s = parse_scenario(dict(MINIMAL, case=4, wind=None, initial={"z": 20.0}), "x", "<test>")
    assert s.initial.z == 20.0 and s.initial.V == load_case(4).initial.V and s.wind_name == "log"


@pytest.mark.parametrize("change, key", [
    ({"plant": "glider"}, "plant"),
    ({"duration_s": -1.0}, "duration_s"),
    ({"surprise": 1}, "surprise"),
    ({"criteria": {"max_abs_energy_drift": "small"}}, "criteria.max_abs_energy_drift"),
    ({"criteria": {"max_g": 3}}, "criteria.max_g"),
    ({"initial": {"x": 0.0, "y": 0.0, "z": 10.0, "V": 14.0, "gamma": 0.0}}, "initial.psi"),
    ({"wind_params": {"W0": 7.8, "bogus": 1.0}}, "wind_params"),
    ({"companion": {"preset": "case9-esc2"}}, "companion.preset"),
    ({"companion": {"preset": "case1-esc2", "config": {"envelope": {"bank_limit_deg": 500.0}}}},
     "companion.config.envelope.bank_limit_deg"),
    ({"bridge": {"plant": {"CL": 9.0}}}, "bridge.plant.CL"),
    ({"bridge": {"plant": {"aircraft": "cessna"}}}, "bridge.plant.aircraft"),
    ({"expect": "maybe"}, "expect"),
])
def test_bad_scenario_names_the_key(change, key):
    with pytest.raises(ConfigError) as err:
        parse_scenario(dict(MINIMAL, **change), "bad", "bad.yaml")
    assert err.value.key == key
    assert str(err.value).startswith("bad.yaml: " + key)


def test_cli_exits_2_naming_the_key(tmp_path, run_cli):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(dict(MINIMAL, criteria={"min_altitude_m": "low"})))
    proc = run_cli("sitl", "run", path, "--out", tmp_path / "out")
    assert proc.returncode == 2
    assert "criteria.min_altitude_m" in proc.stderr
    unknown = run_cli("sitl", "run", "no-such-scenario", "--out", tmp_path / "out")
    assert unknown.returncode == 2 and "no-such-scenario" in unknown.stderr


def test_process_configs_carry_the_scenario():
    s = load_scenario("paper-case2-esc1-point-mass")
    b = bridge_config(s)
    assert b["initial"]["gamma"] == s.initial.gamma and b["wind"] == {"log": s.wind_params}
    assert b["telemetry"]["tick_rate_hz"] == 50.0
    c = companion_config(s)
    assert c["preset"] == "case2-esc1" and c["envelope"]["bank_limit_deg"] == 180.0
    assert c["telemetry"]["rate_hz"] == 50.0


def test_a_scenario_starts_from_its_base_and_states_its_own_description_and_verdict(tmp_path):
    from sitl.run.scenario import scenario_data

    (tmp_path / "parent.yaml").write_text(yaml.safe_dump(dict(MINIMAL, description="parent", expect="pass",
                                                              criteria={"min_altitude_m": 2.0})))
    (tmp_path / "child.yaml").write_text("base: parent\nduration_s: 5.0\ncriteria: {not_ditched: false}\n")
    data = scenario_data(tmp_path / "child.yaml")
    assert data["duration_s"] == 5.0 and data["initial"] == MINIMAL["initial"]
    assert data["criteria"] == {"min_altitude_m": 2.0, "not_ditched": False}  # merged, not replaced
    assert "description" not in data and "expect" not in data  # each file says its own
    (tmp_path / "loop.yaml").write_text("base: loop\n")
    with pytest.raises(ConfigError, match="loop") as err:
        scenario_data(tmp_path / "loop.yaml")
    assert err.value.key == "base"
    (tmp_path / "orphan.yaml").write_text("base: no-such-scenario\n")
    with pytest.raises(ConfigError, match="no-such-scenario"):
        scenario_data(tmp_path / "orphan.yaml")


def test_the_soaring_variants_are_default_with_a_few_lines_and_the_paper_set_is_generated():
    from sitl.run.scenario import SHIPPED, paper_scenarios

    # all but the logarithmic profile's two, whose wind has other parameters than default's
    variants = [p for p in SHIPPED.folder.glob("soar-jsbsim-*.yaml") if "-log-" not in p.name]
    assert len(variants) >= 15 and all("base: default" in p.read_text() for p in variants)
    assert max(len(p.read_text().splitlines()) for p in variants) <= 10
    assert sorted(paper_scenarios()) == sorted(PAPER) and not list(SHIPPED.folder.glob("paper-*.yaml"))
    assert load_scenario("paper-case1-esc1-point-mass").expect == "pass"
    assert load_scenario("paper-case1-esc2-point-mass").expect == "fail"
