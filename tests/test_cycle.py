"""The model-based soaring controller's parts (companion/airframe.py, cycle_plan.py, cycle_tracker.py,
plan_worker.py, drag_estimate.py) and a short closed-loop flight of it (companion/cycle_soaring.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from companion.airframe import CORNER_CL, Airframe
from companion.cycle_plan import CyclePlanner, PlanParams, planner_values, symbolic_profile
from companion.cycle_tracker import TrackerParams, track
from companion.plan_worker import PlanWorker
from companion.wind_profile import LogisticProfile, LogProfile
from sitl.autopilot.cl_schedule import CLSchedule

#: The simulated vehicles' CL schedule (bridge plant.CL_schedule), as the cycle preset states it.
VEHICLE = Airframe(schedule_slope=0.1473, schedule_above_mps=18.7475, schedule_CL_min=0.4268)
PAPER_LAYER = LogisticProfile(7.8, 5.0, 2.0 / 3.0)


@pytest.fixture(scope="module")
def planner() -> CyclePlanner:
    return CyclePlanner(VEHICLE, "logistic")


@pytest.fixture(scope="module")
def family(planner):
    return planner.solve(planner_values(PAPER_LAYER)[1])


def test_the_airframe_holds_the_vehicles_schedule():
    vehicle = CLSchedule(0.1473, 18.7475, 0.4268)
    speeds = np.linspace(5.0, 35.0, 61)
    assert np.allclose(VEHICLE.CL_target(speeds), vehicle.target(1.5, speeds))
    assert all(VEHICLE.CL_target(float(v)) == pytest.approx(vehicle.target(1.5, float(v))) for v in speeds)
    smooth = VEHICLE.CL_target(speeds, smooth=True)
    assert np.max(np.abs(smooth - vehicle.target(1.5, speeds))) <= CORNER_CL * math.log(2.0) + 1e-9
    assert Airframe().CL_target(30.0) == 1.5 and Airframe().one_g_airspeed() == pytest.approx(11.81, abs=0.01)


def test_the_most_robust_loop_in_the_papers_layer(family):
    n = family.nominal
    z, V = family.tables["z"][n], family.tables["V"][n]
    assert family.k_nominal == pytest.approx(2.40, abs=0.05)  # measured: a drag reserve of 140 %
    assert z.min() == pytest.approx(PlanParams().z_floor_m, abs=0.01)  # it bottoms on the floor
    assert 12.0 < z.max() < 16.0 and 9.5 < V.min() < 12.0 and 19.0 < V.max() < 22.0
    assert 6.5 < family.period[n] < 8.0
    for name in ("z", "V", "gamma", "phi"):  # periodic: the table closes on itself
        assert family.tables[name][n, -1] == pytest.approx(family.tables[name][n, 0], abs=1e-3)
    assert np.all(family.tables["psidot"][n] > 0.0)  # the heading, the phase, always advances
    assert np.all(family.tables["phi"][n] <= VEHICLE.bank_max + 1e-6)


def test_smaller_loops_carry_less_energy_and_less_reserve(family):
    assert np.all(np.diff(family.levels) > 0)
    assert family.nominal == len(family.levels) - 1  # the most robust loop is the top member
    assert family.levels[-1] - family.levels[0] == pytest.approx(-min(PlanParams().levels_m), abs=0.05)
    assert np.all(np.diff(family.k) > 0)  # below it, less energy buys less reserve
    assert family.tables["z"][0].max() < family.tables["z"][-1].max()


def test_the_loop_does_not_depend_on_the_polars_scale(planner, family):
    """Scaling the whole polar by f rescales k by 1/f and leaves the most robust loop as it was: a
    datasheet's drag that is wrong by a factor changes nothing the glider flies."""
    scaled = planner.solve(planner_values(PAPER_LAYER)[1], drag_factor=1.5)
    assert scaled.k_nominal == pytest.approx(family.k_nominal / 1.5, rel=1e-4)
    for name in ("z", "V", "phi"):
        assert np.allclose(scaled.tables[name], family.tables[name], atol=1e-2)  # the effort regulariser aside


def test_the_family_is_the_reference_between_its_members(family):
    n = family.nominal
    e = float(family.tables["e"][n, 90])
    theta = family.grid[90]
    ref = family.at(theta, family.level_of(theta, e))
    assert ref["z"] == pytest.approx(family.tables["z"][n, 90], abs=1e-6)
    raised = family.at(theta, family.level_of(theta, e + 3.0))  # above the top: the same loop 3 m higher
    assert raised["z"] == pytest.approx(ref["z"] + 3.0, abs=1e-6) and raised["V"] == pytest.approx(ref["V"])
    low = family.at(theta, family.levels[0] - 5.0)  # below the smallest: the smallest
    assert low["z"] == pytest.approx(family.tables["z"][0, 90], abs=1e-6)


def test_the_tracker_flies_the_planned_bank_on_the_reference_and_less_below_it(family):
    p = TrackerParams(lead_s=0.0)
    n = family.nominal
    i = 200
    theta = family.grid[i]
    z, V, gamma = (float(family.tables[k][n, i]) for k in ("z", "V", "gamma"))
    bank, ref = track(family, p, theta, z, V, gamma, VEHICLE.bank_max)
    assert bank == pytest.approx(float(family.tables["phi"][n, i]), abs=1e-3)
    assert ref["level"] == pytest.approx(family.levels[n], abs=1e-3)
    lower, _ = track(family, p, theta, z - 2.0, math.sqrt(V * V + 2 * 9.8 * 2.0), gamma, VEHICLE.bank_max)
    assert lower < bank  # 2 m low (at the same energy): less bank, more of the lift upwards
    climbing, _ = track(family, p, theta, z, V, gamma + 0.2, VEHICLE.bank_max)
    assert climbing > bank


def test_symbolic_profiles_match_the_fitted_ones():
    casadi = pytest.importorskip("casadi")
    for profile in (PAPER_LAYER, LogProfile(15.0, 0.03)):
        form, values = planner_values(profile)
        z = casadi.SX.sym("z")
        s = casadi.SX.sym("s", len(values))
        f = casadi.Function("f", [z, s], [symbolic_profile(form, [s[i] for i in range(len(values))]).speed(z, xp=casadi)])
        for height in (1.0, 3.0, 5.2, 12.0):
            assert float(f(height, values)) == pytest.approx(float(profile.speed(height)), rel=1e-9)


def test_a_plan_lands_at_its_due_time_and_the_process_gives_what_inline_gives(family):
    form, values = planner_values(PAPER_LAYER)
    inline = PlanWorker(VEHICLE, PlanParams(), "inline", latency_s=1.0)
    assert inline.request(10.0, form, values) and not inline.request(10.5, form, values)  # one at a time
    assert inline.poll(10.9) == (False, None)
    answered, got = inline.poll(11.0)
    assert answered and np.array_equal(got.tables["z"], family.tables["z"])
    worker = PlanWorker(VEHICLE, PlanParams(), "process", latency_s=0.5, wait=True, forms=("logistic",))
    try:
        worker.request(0.0, form, values)
        assert worker.poll(0.4) == (False, None)
        answered, got = worker.poll(0.5)  # waits for the answer: lockstep repeats
        assert answered and np.array_equal(got.tables["z"], family.tables["z"]) and worker.stats.late == 0
    finally:
        worker.close()


def test_in_real_time_a_plan_that_is_not_in_at_its_due_time_is_flown_late():
    form, values = planner_values(PAPER_LAYER)
    worker = PlanWorker(VEHICLE, PlanParams(), "process", latency_s=0.0, wait=False, forms=("logistic",))
    try:
        worker.request(0.0, form, values)
        assert worker.poll(0.0) == (False, None)  # never waits
        for _ in range(400):
            answered, got = worker.poll(0.02)
            if answered:
                break
            import time

            time.sleep(0.01)
        assert answered and got is not None and worker.stats.late == 1
    finally:
        worker.close()


#: Two fits a point-mass flight made 30 s apart (logistic W0, zm, delta, base), and its drag factors:
#: warm-started from the first's loop alone, the second's solve found a loop of k 1.48 where the
#: elliptic guess finds 2.39, and the flight ditched on it.
FIT_195 = ([7.599254173376162, 5.042518669542306, 0.6487214397502405, 0.1884345934534178], 0.9813026487587011)
FIT_225 = ([7.608090081013916, 5.041527725407848, 0.6492047457725778, 0.18242306358531407], 0.9834822139612049)


def test_a_solve_keeps_the_better_of_its_two_starts_and_a_flight_does_not_inherit_the_last_ones():
    cold = CyclePlanner(VEHICLE, "logistic").solve(*FIT_225)
    assert cold.k_nominal > 2.3
    flown = PlanWorker(VEHICLE, PlanParams(), "inline", latency_s=0.0)
    for t, fit in ((0.0, FIT_195), (30.0, FIT_225)):
        flown.request(t, "logistic", *fit)
        answered, family = flown.poll(t)
        assert answered and family is not None
    assert family.k_nominal == pytest.approx(cold.k_nominal, rel=1e-6)
    # the next flight in this process starts from the guess alone, whatever flew before
    fresh = PlanWorker(VEHICLE, PlanParams(), "inline", latency_s=0.0)
    fresh.request(0.0, "logistic", *FIT_225)
    assert np.array_equal(fresh.poll(0.0)[1].tables["z"], cold.tables["z"])


def test_a_monotone_fit_over_a_tall_range_is_cut_to_the_planners_terms_keeping_its_shape():
    """A hand-over at 60 m makes a fit of more height bins than the planner's form holds (it
    raised ValueError and ended the flight): the steps are merged, the profile nearly kept."""
    from companion.cycle_plan import FORMS, MONOTONE_TERMS
    from companion.wind_profile import MonotoneProfile

    centres = tuple(0.5 + 0.5 * k for k in range(90))  # 0.5 m bins up to 45 m
    layer = LogProfile(15.0, 0.03).gradient(np.array(centres))  # a step in every bin: merges matter
    weights = tuple(float(g) * 0.5 if k % 7 else 0.0 for k, g in enumerate(layer))  # some empty bins
    fitted = MonotoneProfile(base=0.1, weights=weights, centres=centres, width=0.4)
    form, values = planner_values(fitted)
    assert form == "monotone" and len(values) == FORMS["monotone"] == 2 * MONOTONE_TERMS + 2
    planned = symbolic_profile(form, values)
    heights = np.linspace(0.0, 45.0, 181)
    assert np.max(np.abs(planned.speed(heights) - fitted.speed(heights))) < 0.1  # of 13 m/s
    assert planned.speed(60.0) == pytest.approx(fitted.speed(60.0), abs=1e-9)  # no wind lost above the steps
