"""The point-mass plant against physics: drag power, glide ratio, ground, frames, batches."""

import math

import numpy as np
import pytest

from companion.objective import G
from sitl.plants.point_mass import GliderParams, PointMassPlant, derivatives, forces
from sitl.wind import CalmAir, LogisticWind

P = GliderParams()


def test_paper_parameters():
    assert (P.mass, P.wing_area, P.CD0, P.K, P.rho, P.g, P.CL) == (8.5, 0.65, 0.033, 0.019, 1.225, 9.8, 1.5)
    assert P.g == G


def test_energy_falls_at_exactly_the_drag_power_in_calm_air():
    plant = PointMassPlant(CalmAir(), [0, 0, 50, 15, -0.1, 0.3], dt=1e-3)
    e_prev, worst = plant.energy(), 0.0
    for _ in range(2000):
        s = plant.state.copy()
        d0 = forces(s, CalmAir()).drag * s[3] / (P.mass * P.g)
        plant.step(0.3)
        d1 = forces(plant.state, CalmAir()).drag * plant.state[3] / (P.mass * P.g)
        e = plant.energy()
        worst = max(worst, abs((e - e_prev) / plant.dt + 0.5 * (d0 + d1)))
        e_prev = e
    assert worst < 1e-4  # m/s: trapezoidal drag power vs RK4 energy change, 1 ms steps


def test_energy_rate_identity_with_wind():
    """de/dt = -D V/(m g) + V Wdot cos(gamma) sin(psi)/g, from the paper's own V-dot equation.

    The paper's text derives the wind term with the opposite sign and calls
    -V Wdot cos(gamma) sin(psi)/g the energy gain (J1); under its own equations of motion
    the wind's contribution to de/dt is +V Wdot cos(gamma) sin(psi)/g, i.e. -J1.
    """
    wind = LogisticWind()
    s = (0.0, 0.0, 5.3, 15.0, 0.3, 1.2)
    d = derivatives(s, 0.4, wind)
    f = forces(s, wind)
    edot = d[2] + s[3] * d[3] / P.g
    wind_term = s[3] * f.wind_rate * math.cos(s[4]) * math.sin(s[5]) / P.g
    assert edot == pytest.approx(-f.drag * s[3] / (P.mass * P.g) + wind_term, rel=1e-12)
    assert wind_term > 0  # climbing north, into the wind from the north, gains energy


def test_wings_level_glide_ratio_matches_polar():
    plant = PointMassPlant(CalmAir(), [0, 0, 500, P.glide_speed(), -math.atan(1 / P.glide_ratio()), 0.0])
    for _ in range(20000):  # 20 s, phugoid settled to the glide
        plant.step(0.0)
    x0, z0 = plant.state[0], plant.state[2]
    for _ in range(5000):
        plant.step(0.0)
    ratio = (plant.state[0] - x0) / (z0 - plant.state[2])
    assert ratio == pytest.approx(P.glide_ratio(), rel=2e-3)
    assert P.glide_ratio() == pytest.approx(1.5 / (0.033 + 0.019 * 2.25))


def test_frames_heading_and_wind_drift():
    """psi from East: psi = 0 flies +x; the North wind pushes the ground track to -y."""
    d = derivatives((0, 0, 20, 15, 0.0, 0.0), 0.0, LogisticWind())
    assert d[0] == pytest.approx(15)
    assert d[1] == pytest.approx(-LogisticWind().speed(20))
    d = derivatives((0, 0, 20, 15, 0.0, math.pi / 2), 0.3, CalmAir())
    # The paper's positive phi turns towards increasing psi: counter-clockwise, a left turn.
    assert d[1] == pytest.approx(15) and d[5] > 0


def test_sea_ends_the_run_cleanly():
    plant = PointMassPlant(LogisticWind(), [0, 0, 3, 14, -0.7, 0.0])
    for _ in range(5000):
        plant.step(0.0)
    assert plant.ditched
    assert 0 < plant.ditch_time[0] < 1.0
    assert np.all(np.isfinite(plant.state)) and plant.state[2] > 0


def test_batch_equals_single_runs():
    starts = np.array([[0, 0, 10, 14, -0.2, 0.1], [5, 1, 20, 16, 0.1, -1.0], [0, 0, 1, 10, -0.5, 0]]).T
    batch = PointMassPlant(LogisticWind(), starts)
    singles = [PointMassPlant(LogisticWind(), starts[:, i]) for i in range(3)]
    bank = np.array([0.2, -0.4, 0.0])
    for _ in range(1500):
        batch.step(bank)
        for i, p in enumerate(singles):
            p.step(float(bank[i]))
    for i, p in enumerate(singles):
        assert np.allclose(batch.state[:, i], p.state, rtol=1e-12, atol=1e-12)
        assert (np.isnan(batch.ditch_time[i]) and not p.ditched) or batch.ditch_time[i] == pytest.approx(p.ditch_time[0])
    assert batch.ditched[2]


def test_bank_lag_is_first_order():
    plant = PointMassPlant(LogisticWind(), [0, 0, 30, 15, 0, 0], bank_time_constant=0.1)
    for _ in range(100):  # one time constant
        plant.step(0.5)
    assert plant.bank == pytest.approx(0.5 * (1 - math.exp(-1)), rel=1e-9)
