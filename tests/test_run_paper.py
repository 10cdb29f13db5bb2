"""Every shipped paper scenario on the point-mass plant, over MAVLink in lockstep: the verdict
is the one its ``expect:`` key states (the key docs/run.md's table is made from)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pytest

from sitl.paper.simulate import run_case
from sitl.run.cli import fly_and_report
from sitl.run.scenario import load_scenario, parse_scenario, shipped_names

POINT_MASS = [n for n in shipped_names() if n.startswith("paper-") and n.endswith("-point-mass")]


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    root = tmp_path_factory.mktemp("paper")

    def one(name):
        # full duration (10 s, one cycle), no figures: the figures are tested elsewhere
        scenario = OFFLINE_LIKE if name == "offline-like" else load_scenario(name)
        return name, fly_and_report(scenario, root / name, figures=False, show_progress=False)

    with ThreadPoolExecutor(max_workers=4) as pool:
        return dict(pool.map(one, ["offline-like"] + POINT_MASS))


# Case 1 with ESC2 over MAVLink, with the loop made like the offline reproduction's: no
# roll-loop lag, 1 kHz physics, 250 Hz telemetry and ESC (offline: 1 kHz, no lag).
OFFLINE_LIKE = parse_scenario({
    "case": 1, "plant": "point-mass", "duration_s": 10.0, "link_rate_hz": 250.0,
    "companion": {"preset": "case1-esc2", "config": {"envelope": {
        "bank_limit_deg": 180.0, "altitude_floor": {"enabled": False}, "min_airspeed": {"enabled": False}}}},
    "bridge": {"plant": {"point_mass": {"physics_rate_hz": 1000, "bank_time_constant_s": 0.0}}},
}, "offline-like", "tests/test_run_paper.py")


def test_the_mavlink_chain_reproduces_the_offline_run(reports):
    """Units, frames, clock and bank sign survive the two processes: same flight as offline
    (measured: drift -7.92 % vs -7.68 %, ranges within 2 cm, 0.02 m/s, 0.02 rad)."""
    report = reports["offline-like"]
    assert report["error"] is None and report["link"]["missed_frames"] == 0
    m = report["metrics"]
    offline = run_case(1, "esc2", duration_s=10.0).metrics
    assert m["drift_rel"] == pytest.approx(offline["drift_rel"], abs=0.01)
    assert m["z_range"] == pytest.approx(offline["z_range"], abs=0.05)
    assert m["V_range"] == pytest.approx(offline["V_range"], abs=0.1)
    # ATTITUDE.roll is NED (right wing down +): the paper's phi is its negative
    assert [-m["phi_range"][1], -m["phi_range"][0]] == pytest.approx(offline["phi_range"], abs=0.03)


def test_there_are_ten(reports):
    assert len(POINT_MASS) == 10


@pytest.mark.parametrize("name", POINT_MASS)
def test_verdict_is_the_documented_one(reports, name):
    report = reports[name]
    assert report["error"] is None, report["error"]
    assert report["metrics"]["flown_s"] > 0
    assert report["verdict"] == load_scenario(name).expect, [c for c in report["criteria"] if not c["pass"]]
