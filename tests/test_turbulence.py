"""Continuous turbulence against MIL-F-8785C / MIL-HDBK-1797 (Dryden, low altitude): the spec's
functions, the point mass's forming filters and JSBSim's own model, each held to the spec
(sigma within 10 %, PSD within 2 dB over a decade around the break frequency), and the two
plants against each other. The filters are simulated directly (no flight): the point mass's
with ``sitl.turbulence.simulate``, JSBSim's with the glider frozen in place."""

from __future__ import annotations


import numpy as np
import pytest
from scipy import integrate, signal

from sitl import turbulence as dryden
from sitl.air import JSBSIM_SEED_FOR_ZERO, MAX_TURBULENCE_SEED, TurbulenceSpec, jsbsim_randomseed

# One condition for both plants: low over the sea, fast, so that a short series holds many
# correlation times (JSBSim steps at 150 Hz, the bridge's rate, for 1000 s: about 2 s of CPU).
HEIGHT_M, AIRSPEED = 3.5, 30.0
SPEC = TurbulenceSpec("light", seed=11)
SETTLE_S = 20.0  # both start at rest: the first seconds are dropped
SIGMA_TOL = 0.10
PSD_TOL_DB = 2.0
PLANT_TOL = 0.10  # JSBSim against the point mass: each sigma within 10 % of the other's


def band_errors_db(x: np.ndarray, fs: float, component: str, scales: dryden.DrydenScales,
                   airspeed: float, bands: int = 5) -> np.ndarray:
    """Welch PSD against the spec's, in dB, over ``bands`` contiguous log bands spanning the
    decade [w_b / sqrt(10), w_b sqrt(10)] around the break frequency w_b = V / L."""
    w_b = dryden.break_frequency(component, scales, airspeed)
    # segments long enough for three Welch bins in the lowest band (0.185 w_b wide)
    f, P = signal.welch(x, fs=fs, nperseg=min(len(x), int(fs * max(16.0, 3 * 2 * np.pi / (0.185 * w_b)))))
    omega, measured = 2 * np.pi * f, P / (2 * np.pi)  # one-sided, per rad/s
    expected = dryden.psd(component, omega, scales, airspeed)
    edges = w_b * np.logspace(-0.5, 0.5, bands + 1)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (omega >= lo) & (omega < hi)
        assert inside.sum() >= 2, "too few Welch bins in a band: lengthen the segments"
        out.append(10 * np.log10(measured[inside].mean() / expected[inside].mean()))
    return np.array(out)


def check_against_spec(series: np.ndarray, fs: float, scales: dryden.DrydenScales, airspeed: float) -> None:
    for i, component in enumerate(dryden.COMPONENTS):
        x = series[:, i]
        sigma = getattr(scales, f"sigma_{component}")
        assert x.std() == pytest.approx(sigma, rel=SIGMA_TOL), component
        errors = band_errors_db(x, fs, component, scales, airspeed)
        assert np.all(np.abs(errors) <= PSD_TOL_DB), (component, errors.round(2))


# --- the specification's functions ----------------------------------------------------------

def test_intensities_and_scales_are_the_specs():
    assert dryden.wind_at_20ft("light") == pytest.approx(15 * 0.514444, rel=1e-5)
    assert dryden.wind_at_20ft("moderate") == pytest.approx(2 * dryden.wind_at_20ft("light"))
    assert dryden.wind_at_20ft("severe") == pytest.approx(3 * dryden.wind_at_20ft("light"))
    assert dryden.wind_at_20ft(4.0) == 4.0
    with pytest.raises(ValueError):
        dryden.wind_at_20ft("strong")
    W20 = dryden.wind_at_20ft("moderate")
    top = dryden.low_altitude_scales(1000 * dryden.FT, W20)  # 0.177 + 0.000823 * 1000 = 1
    assert top.L_u == pytest.approx(1000 * dryden.FT) and top.L_w == pytest.approx(1000 * dryden.FT)
    assert top.sigma_u == pytest.approx(top.sigma_w) == pytest.approx(0.1 * W20)
    low = dryden.low_altitude_scales(5.0, W20)
    h = 5.0 / dryden.FT
    assert low.L_w == pytest.approx(5.0)
    assert low.L_u == pytest.approx(h / (0.177 + 0.000823 * h) ** 1.2 * dryden.FT) and low.L_v == low.L_u
    assert low.sigma_u / low.sigma_w == pytest.approx((0.177 + 0.000823 * h) ** -0.4)
    assert dryden.low_altitude_scales(0.5, W20) == dryden.low_altitude_scales(10 * dryden.FT, W20)  # 10 ft clip


def test_each_psd_integrates_to_sigma_squared_and_is_its_forming_filter():
    scales = dryden.low_altitude_scales(8.0, 5.0)
    for component in dryden.COMPONENTS:
        total, _ = integrate.quad(lambda w: dryden.psd(component, w, scales, 14.0), 0, np.inf, limit=200)
        assert total == pytest.approx(getattr(scales, f"sigma_{component}") ** 2, rel=1e-6)
        omega = np.logspace(-3, 2, 50)
        _, H = signal.freqresp(dryden.forming_filter(component, scales, 14.0), omega)
        assert np.allclose(np.abs(H) ** 2, dryden.psd(component, omega, scales, 14.0), rtol=1e-9)


# --- the point mass's forming filters ---------------------------------------------------------

@pytest.fixture(scope="module")
def point_mass_series():
    dt = 1 / 200  # the bridge's point-mass physics step
    scales = SPEC.scales(HEIGHT_M)
    series = dryden.simulate(scales, AIRSPEED, dt, SPEC.seed, int(2000 / dt))
    return series[int(SETTLE_S / dt):], 1 / dt, scales


def test_point_mass_turbulence_meets_the_spec(point_mass_series):
    check_against_spec(*point_mass_series, AIRSPEED)


def test_point_mass_turbulence_meets_the_spec_at_the_flight_reference():
    """The reference the bridge's point mass uses by default (10 m, 15 m/s): longer scales."""
    dt, spec = 1 / 200, TurbulenceSpec("moderate", seed=5)
    scales = spec.scales()
    series = dryden.simulate(scales, spec.reference_airspeed_mps, dt, spec.seed, int(3000 / dt))
    check_against_spec(series[int(60 / dt):], 1 / dt, scales, spec.reference_airspeed_mps)


def test_the_stepped_filters_give_the_simulated_series():
    scales = SPEC.scales(HEIGHT_M)
    gen = dryden.DrydenTurbulence(scales, AIRSPEED, 1 / 200, seed=3)
    stepped = np.array([gen.step() for _ in range(3000)])  # crosses two noise blocks
    assert np.allclose(stepped, dryden.simulate(scales, AIRSPEED, 1 / 200, 3, 3000), rtol=0, atol=1e-9)
    assert np.all(stepped[0] == 0.0)  # at rest at t = 0
    other = dryden.simulate(scales, AIRSPEED, 1 / 200, 4, 3000)
    assert not np.allclose(stepped, other)  # the seed matters


# --- JSBSim's own model --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def jsbsim_series():
    from sitl.plants.jsbsim_glider import turbulence_series

    dt = 1 / 150  # the bridge's JSBSim physics step
    # a wind from 30 deg: the u axis must follow it (the glider's workaround of JSBSim's mirrored axes)
    series = turbulence_series(SPEC, HEIGHT_M, AIRSPEED, 1000.0, dt=dt, from_deg=30.0)
    return series[int(SETTLE_S / dt):], 1 / dt, SPEC.scales(HEIGHT_M)


def test_jsbsim_turbulence_meets_the_spec(jsbsim_series):
    check_against_spec(*jsbsim_series, AIRSPEED)


def test_the_two_plants_have_the_same_turbulence_statistics(point_mass_series, jsbsim_series):
    pm, js = point_mass_series[0], jsbsim_series[0]
    for i, component in enumerate(dryden.COMPONENTS):
        assert js[:, i].std() == pytest.approx(pm[:, i].std(), rel=PLANT_TOL), component
        assert abs(js[:, i].mean()) < 0.1 * pm[:, i].std() and abs(pm[:, i].mean()) < 0.1 * pm[:, i].std()
    # cross-correlations vanish in both (independent components)
    for series in (pm, js):
        c = np.corrcoef(series.T)
        assert np.all(np.abs(c[np.triu_indices(3, 1)]) < 0.1)


def test_every_seed_flies_its_own_jsbsim_turbulence():
    """JSBSim takes atmosphere/randomseed 0 as 1: turbulence seed 0 goes to JSBSim as a seed
    of its own, seeds from 1 up as themselves."""
    from sitl.plants.jsbsim_glider import turbulence_series

    assert [jsbsim_randomseed(s) for s in (1, 2, 7, MAX_TURBULENCE_SEED)] == [1, 2, 7, MAX_TURBULENCE_SEED]
    assert jsbsim_randomseed(0) == JSBSIM_SEED_FOR_ZERO > MAX_TURBULENCE_SEED
    for bad in (-1, MAX_TURBULENCE_SEED + 1):
        with pytest.raises(ValueError, match="turbulence seed"):
            TurbulenceSpec("light", seed=bad)

    dt = 1 / 150
    settle = int(SETTLE_S / dt)
    series = {seed: turbulence_series(TurbulenceSpec("light", seed=seed), HEIGHT_M, AIRSPEED, 200.0, dt=dt)[settle:]
              for seed in (0, 1, 2)}
    again = turbulence_series(TurbulenceSpec("light", seed=0), HEIGHT_M, AIRSPEED, 200.0, dt=dt)[settle:]
    assert np.array_equal(series[0], again)  # a seed is one realisation
    for a, b in ((0, 1), (0, 2), (1, 2)):
        for i, component in enumerate(dryden.COMPONENTS):
            x, y = series[a][:, i], series[b][:, i]
            # neither the same nor the mirror image (JSBSim's seed 2**31 - 1 - s is seed s negated)
            assert abs(np.corrcoef(x, y)[0, 1]) < 0.3, (a, b, component)
