"""Wind profiles: the paper's values, their gradients, and the log profile's floor."""

import math

import numpy as np
import pytest

from sitl.wind import LogarithmicWind, LogisticWind, make_wind


def test_logistic_paper_values():
    w = LogisticWind()
    assert w.speed(5.0) == pytest.approx(7.8 / 2)
    assert w.speed(100.0) == pytest.approx(7.8)
    assert w.speed(-50.0) == pytest.approx(0.0, abs=1e-12)
    assert w.gradient(5.0) == pytest.approx(7.8 / (4 * 2 / 3))


@pytest.mark.parametrize("wind", [LogisticWind(), LogarithmicWind()])
def test_gradient_is_derivative_of_speed(wind):
    z = np.linspace(0.5, 30, 200)
    h = 1e-6
    numeric = (wind.speed(z + h) - wind.speed(z - h)) / (2 * h)
    assert np.allclose(wind.gradient(z), numeric, rtol=1e-5, atol=1e-7)


def test_log_paper_values():
    w = LogarithmicWind()
    assert w.speed(10.0) == pytest.approx(15.0)
    assert w.speed(20.0) == pytest.approx(15 * math.log(20 / 0.03) / math.log(10 / 0.03))


def test_log_profile_below_floor_is_held_and_finite():
    w = LogarithmicWind(z_floor=0.1)
    z = np.array([0.1, 0.05, 0.03, 0.0, -1.0])
    speeds = w.speed(z)
    assert np.all(np.isfinite(speeds)) and np.all(np.isfinite(w.gradient(z)))
    assert np.allclose(speeds, w.speed(0.1))
    assert speeds[0] > 0
    assert np.all(w.gradient(z[1:]) == 0)
    assert w.gradient(0.2) > 0


def test_log_floor_must_lie_above_roughness():
    with pytest.raises(ValueError, match="z_floor"):
        LogarithmicWind(z_floor=0.01)


def test_make_wind_names():
    assert isinstance(make_wind("log"), LogarithmicWind)
    with pytest.raises(ValueError, match="unknown wind profile"):
        make_wind("tornado")
