"""The campaign summary (sitl.campaign.summary): counts per grid point, and pairs sample by sample."""

from __future__ import annotations

import pytest

from sitl.campaign.summary import SLOPE_MIN, group_summary, lines, paired


def row(law, seed, ditch=None, slope=0.0, sustained=None, error=None, aloft=300.0):
    if sustained is None:
        sustained = ditch is None and slope >= SLOPE_MIN
    return {"law": law, "seed": seed, "ditch_time": ditch, "energy_slope_mps": slope, "aloft_s": aloft if ditch is None
            else ditch, "sustained": None if error else sustained, "error": error}


ROWS = [row("a", 1), row("a", 2, slope=-0.02), row("a", 3, ditch=40.0, slope=0.01), row("a", 4, error="boom"),
        row("b", 1, ditch=100.0), row("b", 2), row("b", 3), row("b", 4)]


def test_each_point_counts_the_ditches_apart_from_the_slopes_that_fell():
    a, b = group_summary(ROWS, ["law"])
    assert (a["law"], a["flights"], a["errors"], a["sustained"], a["stayed_up"], a["slope_met"]) == ("a", 4, 1, 1, 2, 1)
    assert a["aloft_mean_s"] == pytest.approx((300 + 300 + 40) / 3)
    assert a["slope_mean_mps"] == pytest.approx(-0.01) and a["slope_sd_mps"] == pytest.approx(0.02 / 2 ** 0.5)
    assert (b["sustained"], b["stayed_up"], b["slope_met"], b["errors"]) == (3, 3, 3, 0)
    assert "a: 1/4 sustained; 2 stayed up, 1 of them with the energy slope" in lines([a], ["law"])[0]
    assert "1 failed" in lines([a], ["law"])[0]


def test_the_given_order_keeps_a_point_with_no_rows_and_a_lone_flight_has_no_spread():
    points = group_summary([row("b", 1)], ["law"], order=[("a",), ("b",)])
    assert [(p["law"], p["flights"]) for p in points] == [("a", 0), ("b", 1)]
    assert points[0]["slope_mean_mps"] is None and points[1]["slope_sd_mps"] is None
    assert "slope of those up" not in lines(points, ["law"])[1]


def test_pairs_are_counted_sample_by_sample_and_an_errored_flight_pairs_with_nothing():
    p = paired(ROWS, "law", "a", "b", ["seed"])
    assert p == {"samples": 3, "both": 0, "first_only": 1, "second_only": 2, "neither": 0}
    assert paired(ROWS, "law", "b", "a", ["seed"])["first_only"] == 2
    assert paired(ROWS + [row("b", 9)], "law", "a", "b", ["seed"])["samples"] == 3  # flown at one point only
