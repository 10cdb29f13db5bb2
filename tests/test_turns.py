"""A one-way loop taken apart by turns (sitl.soar.turns) and ``python -m sitl soar turns``."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from sitl.soar.turns import (Turn, alternation, end_slopes, energy_map, energy_regulation, map_text, share_at_or_above,
                             slope_floor, turns, window_slopes)


def _loop(n_turns: float, direction: float = 1.0, samples_per_turn: int = 100):
    """A loop at 1 turn per 6 s, lowest half-way round, whose bottom alternates 2.5 m / 6.5 m."""
    t = np.arange(int(n_turns * samples_per_turn)) * 6.0 / samples_per_turn
    heading = direction * 2.0 * math.pi * t / 6.0
    k = np.floor(t / 6.0)
    bottom = np.where(k % 2 == 0, 2.5, 6.5)
    z = bottom + 5.0 * (1.0 + np.cos(2.0 * math.pi * t / 6.0))
    V = np.full_like(t, 15.0)
    return t, z, V, np.angle(np.exp(1j * heading))  # the heading wrapped to (-pi, pi], as measured


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_a_loop_splits_into_its_full_turns_either_way_round(direction):
    t, z, V, psi = _loop(6.5, direction)
    found = turns(t, z, V, psi)
    assert len(found) == 5  # the first and the last, partial, turns are not counted
    assert [round(tr.z_bottom, 1) for tr in found] == [6.5, 2.5, 6.5, 2.5, 6.5]
    assert all(tr.t_end - tr.t_start == pytest.approx(6.0, abs=0.1) for tr in found)
    assert all(a.e_end == b.e_start for a, b in zip(found, found[1:]))  # the turns' energy changes add up


def test_a_heading_that_never_turns_has_no_turns():
    t = np.linspace(0.0, 60.0, 600)
    assert turns(t, 5.0 + np.sin(t), np.full_like(t, 15.0), 0.3 * np.sin(t)) == []
    with pytest.raises(ValueError, match="one sample each"):
        turns(t, t, t, t[:-1])


def _turn(bottom: float, de: float) -> Turn:
    return Turn(t_start=0.0, t_end=6.0, z_bottom=bottom, e_start=25.0, e_end=25.0 + de, e_mean=25.0 + de / 2)


def test_the_energy_map_pools_turns_by_their_bottom():
    pooled = [_turn(2.5, 10.0), _turn(2.7, 8.0), _turn(6.5, -10.0), _turn(9.0, -12.0)]
    bins = energy_map(pooled)
    assert [(b.low, b.high, b.count) for b in bins] == [(2.0, 3.0, 2), (6.0, 8.0, 1), (8.0, math.inf, 1)]
    assert bins[0].mean_delta_e == pytest.approx(9.0) and bins[0].sd_delta_e == pytest.approx(1.0)
    assert sum(b.share for b in bins) == pytest.approx(1.0)
    assert ">= 8" in map_text(bins)
    with pytest.raises(ValueError, match="increasing"):
        energy_map(pooled, (0.0, 3.0, 2.0))


def test_alternation_tells_a_period_two_loop_from_independent_turns():
    assert alternation([_turn(2.5, (-1) ** k * 10.0) for k in range(20)]) == pytest.approx(-1.0)
    rng = np.random.default_rng(3)
    assert abs(alternation([_turn(3.0, d) for d in rng.normal(size=400)])) < 0.2
    assert math.isnan(alternation([_turn(3.0, 1.0), _turn(3.0, 2.0)]))


def test_window_slopes_fit_every_window_flown_and_none_past_the_ditch():
    t = np.arange(0.0, 600.0, 0.02)
    e = 20.0 + 0.01 * t + np.sin(2.0 * math.pi * t / 6.7)  # a trend under a loop's swing
    slopes = window_slopes(t, e)
    assert len(slopes) == 4  # windows ending at 300, 400, 500 and 600 s
    assert slopes == pytest.approx([0.01] * 4, abs=0.001)
    assert len(window_slopes(t, e, t_end=450.0)) == 2
    assert window_slopes(t, e, t_end=250.0) == []
    with pytest.raises(ValueError, match="step_s"):
        window_slopes(t, e, step_s=0.0)


def _levels(levels, period_s: float = 6.0) -> list[Turn]:
    """Turns of 6 s whose mean energies are ``levels`` in order."""
    return [Turn(t_start=k * period_s, t_end=(k + 1) * period_s, z_bottom=3.0, e_start=a, e_end=a, e_mean=a)
            for k, a in enumerate(levels)]


def test_end_slopes_fit_the_last_windows_that_leave_the_start_out():
    t = np.arange(0.0, 600.0, 0.02)
    e = 20.0 + 0.002 * t + np.where(t < 150.0, -0.05 * (150.0 - t), 0.0)  # a start transient, then a slow gain
    ends = end_slopes(t, e, 200.0, 150.0)
    assert list(ends) == [200.0, 300.0, 400.0]  # 500 s would reach back into the first 150 s
    assert all(slope == pytest.approx(0.002, abs=1e-6) for slope in ends.values())
    ends = end_slopes(t, e, 200.0, 100.0)
    assert list(ends) == [200.0, 300.0, 400.0, 500.0] and ends[500.0] > 0.0025  # the transient shows in it


def test_energy_regulation_tells_deadbeat_from_a_random_walk_and_an_alternation():
    rng = np.random.default_rng(5)
    deadbeat = energy_regulation([_levels(27.0 + 3.0 * rng.standard_normal(2000))])
    assert deadbeat.restoring == pytest.approx(-1.0, abs=0.05)  # each level is a fresh draw
    assert deadbeat.innovation_sd == pytest.approx(3.0, rel=0.05)
    assert deadbeat.period_s == pytest.approx(6.0) and deadbeat.changes == 1999
    walk = energy_regulation([_levels(27.0 + np.cumsum(rng.standard_normal(2000)))])
    assert abs(walk.restoring) < 0.05 and walk.innovation_sd == pytest.approx(1.0, rel=0.05)
    two_flights = [_levels([23.0, 32.0] * 20), _levels([20.0, 29.0] * 20)]  # each about its own mean
    alternating = energy_regulation(two_flights)
    assert alternating.restoring == pytest.approx(-2.0) and alternating.innovation_sd == pytest.approx(0.0, abs=1e-9)
    assert energy_regulation([_levels([25.0, 25.0, 25.0])]) is None  # no change of level to fit
    assert energy_regulation([_levels([25.0, 26.0])]) is None  # one change


def test_the_slope_floor_is_the_spread_of_window_slopes_over_independent_turn_levels():
    """The formula against the criterion's own fit (energy_slope at 50 Hz) over 2,000 windows
    of 200 s whose turns of 6 s each hold an independent level of sd 4 m."""
    rng = np.random.default_rng(8)
    per_turn = 300  # 6 s at 50 Hz
    t = np.arange(34 * per_turn) * 0.02
    measured = []
    for _ in range(2000):
        e = np.repeat(27.0 + 4.0 * rng.standard_normal(34), per_turn)
        measured.append(window_slopes(t, e, window_s=200.0, step_s=100.0, start_s=t[-1] - 200.0)[0])
    assert np.std(measured) == pytest.approx(slope_floor(4.0, 6.0, 200.0), rel=0.08)
    assert slope_floor(4.0, 6.0, 400.0) < slope_floor(4.0, 6.0, 200.0) / 2.5  # ~ window^-1.5
    assert slope_floor(0.0, 6.0) == 0.0 and slope_floor(1.0, 150.0) == math.inf
    with pytest.raises(ValueError, match="period_s"):
        slope_floor(1.0, 0.0)
    assert share_at_or_above(-0.005, np.std(measured)) == pytest.approx(np.mean(np.array(measured) >= -0.005),
                                                                         abs=0.03)
    assert share_at_or_above(-0.005, 0.0) == 1.0 and share_at_or_above(0.0, 0.01) == pytest.approx(0.5)


def test_soar_turns_maps_the_loiter_laws_turns_offline(tmp_path):
    """60 s of the loiter law in smooth air: turns that bottom in the shear layer (2-3 m) gain
    energy and those that stay above it (>= 6 m) lose it; the figure is drawn."""
    figure = tmp_path / "turns.png"
    proc = subprocess.run([sys.executable, "-m", "sitl", "soar", "turns", "soar-jsbsim-loiter", "--duration", "60",
                           "--figure", str(figure)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("seed 1: aloft 60.0 s")
    rows = {ln.split()[0]: float(ln.split()[3]) for ln in lines[2:] if ln[:1].isdigit()}
    assert rows["2-3"] > 0 > rows["6-8"], proc.stdout
    assert "turn-to-turn energy" in proc.stdout and "would still see window slopes" in proc.stdout
    budget = next(ln for ln in lines if ln.startswith("energy budget per turn"))
    shear = float(budget.split("mean shear's work ")[1].split(",")[0])
    rest = float(budget.split("(drag, vertical air) ")[1].split(",")[0])
    assert shear > 5.0 and rest < -5.0, budget  # the shear pays for the drag; smooth air has no gust work
    assert "gusts' work +0.00, 0.00" in budget or "gusts' work -0.00, 0.00" in budget, budget
    assert "with the gusts' work in the fit" not in proc.stdout
    assert figure.stat().st_size > 10_000
    assert int.from_bytes(figure.read_bytes()[16:20], "big") > 1800  # PNG width: three panels, the budget's too


def test_soar_turns_refuses_seeds_without_turbulence():
    proc = subprocess.run([sys.executable, "-m", "sitl", "soar", "turns", "soar-jsbsim-loiter", "--seeds", "3"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "turbulence" in proc.stderr


def test_soar_turns_flies_its_seeds_in_processes_with_the_same_result():
    """Two 40 s light-turbulence flights in two worker processes print what one process prints."""
    def turns_output(*extra):
        proc = subprocess.run([sys.executable, "-m", "sitl", "soar", "turns", "soar-jsbsim-loiter-turbulence-light",
                               "--seeds", "2", "--duration", "40", *extra], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        return proc.stdout

    serial = turns_output("--workers", "1")
    assert "a loop that also made up for every gust within its turn would see window slopes of sd" in serial
    assert serial.startswith("seed 1: ") and "\nseed 2: " in serial and "energy budget per turn" in serial
    assert turns_output("--workers", "2") == serial
    refused = subprocess.run([sys.executable, "-m", "sitl", "soar", "turns", "soar-jsbsim-loiter", "--workers", "0"],
                             capture_output=True, text=True, timeout=60)
    assert refused.returncode == 2 and "--workers" in refused.stderr
