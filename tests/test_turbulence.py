"""Continuous turbulence against MIL-F-8785C / MIL-HDBK-1797 (Dryden, low altitude): the spec's
functions, the point mass's forming filters and JSBSim's own model, each held to the spec
(sigma within 10 %, PSD within 2 dB over a decade around the break frequency), and the two
plants against each other. Then the ``marine`` intensity (``sitl.marine_turbulence``) against
its own spec in the same way, at three heights, and what JSBSim's MIL model gives for it. The
filters are simulated directly (no flight): the point mass's with ``sitl.turbulence.simulate``,
JSBSim's with the glider frozen in place."""

from __future__ import annotations

import dataclasses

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


# --- the marine intensity (sitl/marine_turbulence.py), against its own spec ------------------------
#
# u* from the mean wind, sigma_u, sigma_v, sigma_w = 2.4, 1.9, 1.25 u* at every height, MIL-F-8785C's
# scale lengths. The point mass flies the spec itself; JSBSim its MIL model at W20 = 12.5 u*, whose
# sigma_w is the spec's and whose sigma_u, sigma_v follow MIL's height law (docs/bridge.md).

from sitl import marine_turbulence as marine  # noqa: E402
from sitl.wind import LogarithmicWind, LogisticWind  # noqa: E402

MARINE_U_STAR = 1.0  # m/s: the sigmas are then the ratios themselves
MARINE = TurbulenceSpec("marine", seed=11, friction_velocity=marine.FrictionVelocity(MARINE_U_STAR, "given"))
#: (height m, airspeed m/s, seed): the bottom of a loop (below 10 ft, where both models clip), the
#: paper's reference height, the top of a loop. The airspeed only sets the time scale L / V of the
#: frozen pattern: faster higher up, so that each 1000 s series (2000 s for the cheap point mass)
#: holds about as many correlation times, and its lowest PSD band as many Welch segments.
MARINE_HEIGHTS = ((3.0, 30.0, 11), (10.0, 60.0, 12), (25.0, 120.0, 13))
MARINE_JSBSIM_S, MARINE_POINT_MASS_S = 1000.0, 2000.0
#: JSBSim against the marine spec: sigma_w within 8 %, sigma_u within 15 % (the MIL height law
#: takes it from +2 % at 3 m to -8.5 % at 25 m; a 1000 s series scatters by about +-5 %: seeds 1-8
#: gave -13.0 % at worst, at 25 m).
JSBSIM_MARINE_SIGMA_W_TOL, JSBSIM_MARINE_SIGMA_U_TOL = 0.08, 0.15


def test_the_papers_log_layer_carries_its_own_friction_velocity():
    fv = marine.friction_velocity(LogarithmicWind(V_ref=15.0, z_ref=10.0, z0=0.03))
    assert fv.u_star_mps == pytest.approx(0.4 * 15.0 / np.log(10.0 / 0.03), rel=1e-12)
    assert fv.u_star_mps == pytest.approx(1.033, abs=5e-4)
    assert fv.source.startswith("log profile") and fv.drag_coefficient is None
    # a given u* wins
    assert marine.friction_velocity(LogarithmicWind(), given=0.5).u_star_mps == 0.5


def test_the_logistic_layer_gets_its_friction_velocity_from_the_10_m_wind_and_the_sea_drag():
    fv = marine.friction_velocity(LogisticWind(W0=7.8))
    U10 = 7.8 / (1 + np.exp(-(10.0 - 5.0) / (2.0 / 3.0)))
    assert fv.U10_mps == pytest.approx(U10) and fv.drag_coefficient == 1.2e-3  # Large and Pond: 4 <= U10 < 11
    assert fv.u_star_mps == pytest.approx(np.sqrt(1.2e-3) * U10) == pytest.approx(0.270, abs=5e-4)
    # the drag law, held at its ends outside the 4..25 m/s it was measured over
    assert marine.large_pond_drag_coefficient(2.0) == marine.large_pond_drag_coefficient(10.9) == 1.2e-3
    assert marine.large_pond_drag_coefficient(20.0) == pytest.approx(1.79e-3)
    assert marine.large_pond_drag_coefficient(40.0) == marine.large_pond_drag_coefficient(25.0)
    # Charnock's relation (open ocean) agrees within 5 % over 7-15 m/s
    for U in (7.0, 7.8, 10.0, 15.0):
        assert marine.charnock_friction_velocity(U) == pytest.approx(marine.drag_law_friction_velocity(U), rel=0.05)
    assert marine.friction_velocity(LogisticWind(W0=0.0)).u_star_mps == 0.0


def test_marine_sigmas_are_the_surface_layers_at_every_height_with_milspec_scale_lengths():
    for h in (0.5, 3.0, 10.0, 25.0, 100.0):
        s, mil = MARINE.scales(h), dryden.low_altitude_scales(h, 1.0)
        assert (s.sigma_u, s.sigma_v, s.sigma_w) == pytest.approx((2.4, 1.9, 1.25), rel=1e-12)
        assert (s.L_u, s.L_v, s.L_w) == (mil.L_u, mil.L_v, mil.L_w)
    assert not MARINE.height_scaled and TurbulenceSpec("light").height_scaled


def test_the_jsbsim_setting_for_the_marine_sigmas():
    """W20 = 12.5 u*: JSBSim's sigma_w is the spec's at every height; its sigma_u (= its sigma_v)
    follows MIL's height law: within +3 / -9 % of 2.4 u* over 2-25 m, sigma_v 15-30 % above 1.9 u*."""
    assert MARINE.W20 == pytest.approx(12.5 * MARINE_U_STAR)
    for h in (2.0, 3.0, 5.0, 10.0, 15.0, 20.0, 25.0):
        js, spec = MARINE.jsbsim_scales(h), MARINE.scales(h)
        assert js.sigma_w == pytest.approx(spec.sigma_w, rel=1e-12)
        assert -0.09 <= js.sigma_u / spec.sigma_u - 1 <= 0.03, h
        assert 0.15 <= js.sigma_v / spec.sigma_v - 1 <= 0.30, h
        assert (js.L_u, js.L_w) == (spec.L_u, spec.L_w)


def test_the_config_scales_marine_to_the_profile_and_the_report_records_it(tmp_path):
    from sitl.air import air_spec_from_config
    from sitl.bridge.config import load_config
    from sitl.bridge.plants import disturbance_record

    path = tmp_path / "b.yaml"
    path.write_text("turbulence: {intensity: marine, seed: 4}\n")
    for wind_name, profile, u_star in (("log", LogarithmicWind(), 1.0329), ("logistic", LogisticWind(), 0.2700)):
        config = load_config(path, "jsbsim", wind_name)
        record = disturbance_record("jsbsim", wind_name, config)["turbulence"]
        assert record["marine"]["friction_velocity_mps"] == pytest.approx(u_star, abs=1e-4)
        assert record["marine"]["sigma_u_mps"] == pytest.approx(2.4 * u_star, abs=1e-3)
        assert record["marine"]["sigma_w_mps"] == pytest.approx(1.25 * u_star, abs=1e-3)
        assert record["scales_at_reference"]["sigma_v"] == pytest.approx(1.9 * u_star, abs=1e-3)
        # the JSBSim setting used
        assert record["W20_mps"] == pytest.approx(12.5 * u_star, abs=1e-3)
        assert record["jsbsim"]["windspeed_at_20ft_AGL_fps"] == pytest.approx(12.5 * u_star / dryden.FT, abs=1e-2)
        assert record["jsbsim"]["severity"] == 3 if 12.5 * u_star / dryden.KNOT <= 22.5 else 4
        assert record["jsbsim"]["scales_at_reference"]["sigma_w"] == pytest.approx(1.25 * u_star, abs=1e-3)
        assert air_spec_from_config(profile, config, 1 / 150).turbulence.u_star == pytest.approx(u_star, abs=1e-4)
    path.write_text("turbulence: {intensity: marine, friction_velocity_mps: 0.6}\n")
    record = disturbance_record("point-mass", "log", load_config(path, "point-mass", "log"))["turbulence"]
    assert record["marine"]["friction_velocity_mps"] == 0.6 and record["marine"]["source"] == "given"


@pytest.mark.parametrize("section, key", [
    ({"intensity": "marin"}, "turbulence.intensity"),
    ({"intensity": "light", "friction_velocity_mps": 0.5}, "turbulence.friction_velocity_mps"),
    ({"intensity": "marine", "friction_velocity_mps": -0.1}, "turbulence.friction_velocity_mps"),
    ({"intensity": "marine", "friction_velocity_mps": 9.0}, "turbulence.friction_velocity_mps"),
    ({"intensity": "marine", "friction_velocity_mps": "strong"}, "turbulence.friction_velocity_mps"),
])
def test_a_bad_marine_key_is_named(tmp_path, section, key):
    import yaml

    from companion.schema import ConfigError
    from sitl.bridge.config import load_config

    path = tmp_path / "b.yaml"
    path.write_text(yaml.safe_dump({"turbulence": section}))
    with pytest.raises(ConfigError) as err:
        load_config(path, "point-mass", "logistic")
    assert err.value.key == key, str(err.value)


def test_a_bad_marine_value_exits_2_naming_the_key(run_cli, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("turbulence: {intensity: light, friction_velocity_mps: 0.4}\n")
    result = run_cli("sitl", "bridge", "--config", path, timeout=60)
    assert result.returncode == 2 and "turbulence.friction_velocity_mps" in result.stderr, result.stderr


@pytest.mark.parametrize("height, airspeed, seed", MARINE_HEIGHTS)
def test_point_mass_marine_turbulence_meets_its_spec(height, airspeed, seed):
    """The point mass's forming filters made for each height: sigma within 10 %, PSD within 2 dB."""
    dt = 1 / 200
    scales = MARINE.scales(height)
    series = dryden.simulate(scales, airspeed, dt, seed, int((MARINE_POINT_MASS_S + SETTLE_S) / dt))
    check_against_spec(series[int(SETTLE_S / dt):], 1 / dt, scales, airspeed)


def test_point_mass_marine_turbulence_is_the_same_at_every_height():
    from sitl.air import AirSpec, PointMassAir
    from sitl.wind import MeanWind

    def series(spec, z):
        air = PointMassAir(AirSpec(MeanWind(LogisticWind(), 20.0), spec), 1 / 200)
        state = np.array([0.0, 0.0, z, 15.0, 0.0, 0.0])
        out = []
        for k in range(600):
            air.begin_step(k / 200, state, 1 / 200)
            out.append(air.extra((k + 1) / 200))
        return np.array(out)

    assert np.array_equal(series(MARINE, 2.0), series(MARINE, 25.0))
    light = TurbulenceSpec("light", seed=11)
    low, high = series(light, 2.0), series(light, 25.0)  # MIL: the horizontal sigmas fall with height
    assert np.array_equal(low[:, 2], high[:, 2]) and np.abs(high[:, :2]).sum() < np.abs(low[:, :2]).sum()


@pytest.fixture(scope="module")
def jsbsim_marine_series():
    from sitl.plants.jsbsim_glider import turbulence_series

    dt = 1 / 150
    return {height: turbulence_series(dataclasses.replace(MARINE, seed=seed), height, airspeed,
                                      MARINE_JSBSIM_S + SETTLE_S, dt=dt)[int(SETTLE_S / dt):]
            for height, airspeed, seed in MARINE_HEIGHTS}


@pytest.mark.parametrize("height, airspeed, seed", MARINE_HEIGHTS)
def test_jsbsim_marine_turbulence_against_its_spec(jsbsim_marine_series, height, airspeed, seed):
    """JSBSim at W20 = 12.5 u*: its own MIL model (sigma within 10 %, PSD within 2 dB: the
    scale lengths, so the spectral shape, are the spec's), and against the marine spec:
    sigma_w within 8 %, sigma_u within 15 %; its sigma_v is MIL's (= sigma_u), not 1.9 u*."""
    series = jsbsim_marine_series[height]
    check_against_spec(series, 150.0, MARINE.jsbsim_scales(height), airspeed)
    spec = MARINE.scales(height)
    sigma_u, sigma_v, sigma_w = series.std(axis=0)
    assert sigma_w == pytest.approx(spec.sigma_w, rel=JSBSIM_MARINE_SIGMA_W_TOL)
    assert sigma_u == pytest.approx(spec.sigma_u, rel=JSBSIM_MARINE_SIGMA_U_TOL)
    assert sigma_v > 1.1 * spec.sigma_v  # the known gap (docs/bridge.md): JSBSim ties sigma_v to sigma_u
