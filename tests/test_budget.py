"""The wind's work on a glider's energy (sitl.soar.budget), and the turns' share of it (sitl.soar.turns)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl.air import AirSpec
from sitl.gusts import CosineGust
from sitl.plants.base import InitialState
from sitl.plants.point_mass import GliderParams
from sitl.plants.point_mass_vehicle import PointMassVehicle
from sitl.soar.budget import WindWork, mean_wind_along, wind_work
from sitl.soar.turns import Turn, energy_regulation, turns
from sitl.wind import LogisticWind, MeanWind, WindChange


def test_a_headwind_that_rises_gives_energy_and_a_tailwind_takes_it():
    """Flying North at 15 m/s through air whose wind towards the South grows from 0 to 2 m/s:
    the airspeed gains 2 m/s at once, 15 * 2 / g of energy, whether the mean or a gust did it."""
    n = 101
    air_north = np.full(n, 15.0)
    rising = -np.linspace(0.0, 2.0, n)  # the wind towards the South, m/s
    zero = np.zeros(n)
    as_gust = wind_work(air_north + rising, zero, rising, zero, zero, zero, g=9.8)
    assert as_gust.gust[-1] == pytest.approx(15.0 * 2.0 / 9.8) and not as_gust.shear.any()
    as_mean = wind_work(air_north + rising, zero, rising, zero, rising, zero, g=9.8)
    assert as_mean.shear[-1] == pytest.approx(15.0 * 2.0 / 9.8) and not as_mean.gust.any()
    tailwind = wind_work(-air_north + rising, zero, rising, zero, zero, zero, g=9.8)  # flying South
    assert tailwind.gust[-1] == pytest.approx(-15.0 * 2.0 / 9.8)
    assert as_gust.gust[0] == 0.0 and len(as_gust.gust) == n
    with pytest.raises(ValueError, match="one sample each"):
        wind_work(air_north, zero[:-1], rising, zero, zero, zero)


def test_the_budget_closes_on_the_point_mass_in_a_veering_shear_with_a_gust():
    """The paper's equations flown through a shear from 20 deg, then a 1-cosine gust of 3 m/s
    from 60 deg: the energy's change is the shear's work plus the gust's less the drag, to
    well under a millimetre (the log at 50 Hz, the physics at 1 kHz)."""
    params = GliderParams()
    mean = MeanWind(LogisticWind(W0=7.8), from_deg=20.0)
    air = AirSpec(mean, gusts=(CosineGust(amplitude_mps=3.0, length_m=40.0, at_time_s=1.0, from_deg=60.0),))
    vehicle = PointMassVehicle(LogisticWind(W0=7.8), InitialState(0.0, 0.0, 12.0, 16.0, 0.0, math.pi / 2), params,
                               dt=1e-3, air=air)
    rows = []
    for step in range(8000):
        if step % 20 == 0:
            s = vehicle.state()
            rows.append((s.t, s.z, s.V, s.v_north, s.v_east, s.wind_north, s.wind_east))
        vehicle.step(-0.5)
    t, z, V, v_north, v_east, wind_north, wind_east = np.array(rows).T
    work = wind_work(v_north, v_east, wind_north, wind_east, *mean_wind_along(mean, t, z), g=params.g)
    sink = 0.5 * params.rho * V ** 3 * params.wing_area * params.drag_coefficient(params.CL) / (params.mass * params.g)
    drag = np.concatenate([[0.0], np.cumsum(0.5 * (sink[1:] + sink[:-1]) * np.diff(t))])
    e = z + V ** 2 / (2.0 * params.g)
    assert np.ptp(work.gust) > 3.0 and abs(work.shear[-1]) > 0.1  # both are there to be booked
    assert np.abs((e - e[0]) - work.shear - work.gust + drag).max() < 1e-3


def test_the_mean_wind_along_a_path_follows_its_schedule():
    mean = MeanWind(LogisticWind(W0=7.8), changes=(WindChange(10.0, "W0", 5.0, 0.0),))
    north, east = mean_wind_along(mean, [0.0, 20.0], [30.0, 30.0])
    assert north == pytest.approx([-7.8, -5.0], abs=1e-6) and east == pytest.approx([0.0, 0.0], abs=1e-12)
    steady_north, _ = mean_wind_along(MeanWind(LogisticWind(W0=7.8)), [0.0, 1.0], [5.0, 30.0])
    assert steady_north == pytest.approx([-3.9, -7.8], abs=1e-6)


def test_each_turn_books_its_share_of_the_work():
    """Three full turns of 6 s at 50 Hz under a gust work that grows 1 m a second: each turn books
    6 m, its mean level is its middle, and the shear's half stays zero."""
    t = np.arange(0.0, 24.5, 0.02)  # the partial turns at either end are left out
    psi = np.angle(np.exp(1j * 2.0 * math.pi * t / 6.0))
    z, V = np.full_like(t, 10.0), np.full_like(t, 15.0)
    found = turns(t, z, V, psi, work=WindWork(shear=np.zeros_like(t), gust=t.copy()))
    assert len(found) == 3
    assert [tr.gust_work for tr in found] == pytest.approx([6.0] * 3, abs=0.03)
    assert [tr.gust_level for tr in found] == pytest.approx([9.0, 15.0, 21.0], abs=0.03)
    assert all(tr.shear_work == 0.0 for tr in found)
    assert math.isnan(turns(t, z, V, psi)[0].gust_work)
    with pytest.raises(ValueError, match="wind work"):
        turns(t, z, V, psi, work=WindWork(shear=t[:-1], gust=t[:-1]))


def test_energy_regulation_separates_the_gusts_part_of_the_innovation():
    """Levels restored every turn, but 40 % of each turn's change of gust work (sd 4 m) stays in
    the next level, on top of the loop's own scatter of 1 m: the fit finds both."""
    rng = np.random.default_rng(11)
    n = 3000
    gust_level = np.cumsum(4.0 * rng.standard_normal(n))
    level = np.empty(n)
    level[0] = 27.0
    for k in range(n - 1):
        level[k + 1] = 27.0 + 0.4 * (gust_level[k + 1] - gust_level[k]) + 1.0 * rng.standard_normal()
    sequence = [Turn(t_start=6.0 * k, t_end=6.0 * (k + 1), z_bottom=3.0, e_start=a, e_end=a, e_mean=a,
                     gust_level=g) for k, (a, g) in enumerate(zip(level, gust_level))]
    fit = energy_regulation([sequence])
    assert fit.restoring == pytest.approx(-1.0, abs=0.05)
    assert fit.gust_share == pytest.approx(0.4, abs=0.02) and fit.gust_sd == pytest.approx(4.0, rel=0.05)
    assert fit.harvest_innovation_sd == pytest.approx(1.0, rel=0.05)
    assert fit.innovation_sd == pytest.approx(math.hypot(1.6, 1.0), rel=0.05)  # without the gusts in the fit
    no_budget = energy_regulation([[Turn(6.0 * k, 6.0 * (k + 1), 3.0, a, a, a) for k, a in enumerate(level)]])
    assert math.isnan(no_budget.gust_share) and math.isnan(no_budget.harvest_innovation_sd)
