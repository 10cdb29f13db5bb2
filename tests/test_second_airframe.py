"""The second airframe, ds3m (a 3 m, 5 kg RC dynamic-soaring glider): its JSBSim model, its loops,
its point mass from the same numbers, the bridge key that chooses it, and its companion preset,
which is `cycle` with only an airframe section of its own."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pytest
import yaml

from companion.airframe import Airframe
from companion.controllers import load_preset
from companion.flight_model import GliderParams
from companion.schema import ConfigError
from jsbsim_models.root import ROOT, aircraft_file
from sitl.aircraft import NAMES, aircraft, airframe_numbers, drag_polar
from sitl.plants.base import InitialState
from sitl.plants.jsbsim_glider import FT, JSBSimGlider
from sitl.plants.performance import bank_sine, bank_step, cl_hold_in_bank, cross_validate, trimmed_glide
from sitl.wind import CalmAir
from test_jsbsim_glider import polar_error_through_a_manoeuvre

DS3M = "ds3m"
PRESETS = ROOT.parent / "companion" / "presets"


# ---- one source of truth -----------------------------------------------------------------
def test_the_table_reads_each_airframe_from_its_xml():
    assert NAMES == ("albatross", DS3M)
    paper = GliderParams()
    albatross = airframe_numbers("albatross")
    assert (albatross.mass_kg, albatross.wing_area_m2, albatross.CD0, albatross.K) == (
        paper.mass, paper.wing_area, paper.CD0, paper.K)
    ds = aircraft(DS3M)
    assert (ds.airframe.mass_kg, ds.airframe.wing_area_m2, ds.airframe.span_m) == (5.0, 0.5, 3.0)
    assert (ds.airframe.CD0, ds.airframe.K, ds.CL) == (0.018, 0.0208, 0.95)
    assert ds.airframe.aspect_ratio == pytest.approx(18.0)
    assert 1 / (math.pi * ds.airframe.aspect_ratio * ds.airframe.K) == pytest.approx(0.85, abs=0.005)  # Oswald e
    p = ds.glider_params()
    assert (p.mass, p.wing_area, p.CD0, p.K, p.CL) == (5.0, 0.5, 0.018, 0.0208, 0.95)
    with pytest.raises(ValueError, match="cessna"):
        aircraft("cessna")


def test_a_drag_that_is_not_the_parabolic_polar_is_refused():
    bad = ET.fromstring("<fdm_config><aerodynamics><axis name='DRAG'><function name='aero/force/drag'>"
                        "<product><property>aero/qbar-psf</property><value>0.03</value></product>"
                        "</function></axis></aerodynamics></fdm_config>")
    with pytest.raises(ValueError, match="CD0 \\+ K CL"):
        drag_polar(bad)


def test_the_schedule_is_the_albatross_s_in_units_of_the_one_g_speed():
    """Both vehicles fly the same load factor against V / V1 (V1: the 1-g speed at the held CL)."""
    alb, ds = aircraft("albatross"), aircraft(DS3M)
    for ratio in (1.0, 1.6, 2.0, 2.5, 3.0):
        loads = []
        for a in (alb, ds):
            V = ratio * a.one_g_airspeed()
            CL = a.vehicle.CL_schedule.target(a.CL, V)
            loads.append(a.glider_params().load_factor(V, CL))
        assert loads[1] == pytest.approx(loads[0], rel=0.003), ratio


# ---- the JSBSim model ----------------------------------------------------------------------
def test_model_loads_from_the_repository_with_its_numbers():
    g = JSBSimGlider(CalmAir(), trimmed_glide(aircraft=DS3M), aircraft=DS3M)
    f = g.fdm
    assert f["inertia/mass-slugs"] * 14.593902937 == pytest.approx(5.0, rel=1e-6)
    assert f["metrics/Sw-sqft"] * FT * FT == pytest.approx(0.5, rel=1e-6)
    assert f["metrics/bw-ft"] * FT == pytest.approx(3.0, rel=1e-6)
    assert f.get_propulsion().get_num_engines() == 0
    assert f["ap/config/alpha_zero_lift"] == pytest.approx(-0.0454)  # its own lift curve in its loops
    assert g.state().CL == pytest.approx(0.95, abs=0.01)  # the vehicle's held CL by default
    g.close()
    text = aircraft_file(DS3M).read_text()
    for phrase in ("0.018 + 0.0208 CL^2", "strip theory", "Helmbold", "Sukumar and Selig", "build-up"):
        assert phrase in text


def test_drag_polar_holds_at_every_CL_it_flies():
    g = JSBSimGlider(CalmAir(), trimmed_glide(aircraft=DS3M), aircraft=DS3M)
    error, CL_range = polar_error_through_a_manoeuvre(g, 0.018, 0.0208)
    assert error < 1e-9 and CL_range > 0.1


def test_it_holds_its_CL_in_a_banked_glide():
    c = cl_hold_in_bank(45.0, settle_s=8.0, hold_s=6.0, aircraft=DS3M)
    assert c.max_error <= 0.05 and c.mean_CL == pytest.approx(0.95, abs=0.01)
    assert 43.0 < c.bank_deg_range[0] and c.bank_deg_range[1] < 47.0


def test_its_bank_loop_meets_the_albatross_s_tolerances():
    s = bank_step(30.0, aircraft=DS3M)
    assert s.rise_time_s <= 0.6 and s.overshoot < 0.10 and s.steady_error_deg < 1.0
    m = bank_sine(0.2, 5.0, aircraft=DS3M)
    assert 0.7 <= m.amplitude_ratio <= 1.3 and 0 <= m.lag_s < 0.3


def test_point_mass_and_jsbsim_agree_in_gentle_flight():
    x = cross_validate(InitialState(0.0, 0.0, 20.0, 16.0, 0.0, 0.0), duration_s=10.0, aircraft=DS3M)
    assert x.max_energy_error < 0.05 and x.max_altitude_error_m < 2.0
    assert x.z_range_m[1] - x.z_range_m[0] > 5.0 and x.V_range[1] - x.V_range[0] > 4.0


# ---- the bridge chooses it -----------------------------------------------------------------
def test_the_bridge_key_gives_both_plants_the_same_aircraft():
    from sitl.bridge.config import load_config
    from sitl.bridge.plants import cl_schedule_from_config, make_plant, make_wind_from_config

    config = load_config()
    assert config["plant"]["aircraft"] == "albatross" and config["plant"]["CL"] is None
    config["plant"]["aircraft"] = DS3M
    config["plant"]["CL_schedule"]["enabled"] = True
    schedule = cl_schedule_from_config(config["plant"])
    assert schedule == aircraft(DS3M).vehicle.CL_schedule
    wind = make_wind_from_config("logistic", config)
    pm = make_plant("point-mass", wind, config)
    assert pm.params == aircraft(DS3M).glider_params() and pm.CL_schedule == schedule
    jsb = make_plant("jsbsim", wind, config)
    assert jsb.aircraft.name == DS3M and jsb.loop_config.CL_target == 0.95
    assert jsb.loop_config.CL_schedule == schedule
    jsb.close()


def test_a_bad_aircraft_key_is_named(tmp_path):
    from sitl.bridge.config import load_config

    path = tmp_path / "bad.yaml"
    path.write_text("plant: {aircraft: cessna}\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert err.value.key == "plant.aircraft"


# ---- the companion's preset ----------------------------------------------------------------
def test_the_preset_is_cycle_with_only_an_airframe_section():
    raw = yaml.safe_load((PRESETS / "cycle-ds3m.yaml").read_text())
    assert set(raw) == {"description", "preset", "airframe"} and raw["preset"] == "cycle"
    ours, cycle = load_preset("cycle-ds3m"), load_preset("cycle")
    assert {k: v for k, v in ours.items() if k != "airframe"} == {k: v for k, v in cycle.items() if k != "airframe"}


def test_the_preset_describes_the_simulated_glider_truthfully():
    section = Airframe.from_config(load_preset("cycle-ds3m")["airframe"])
    ds = aircraft(DS3M)
    assert section.glider_params() == ds.glider_params()
    assert (section.schedule_slope, section.schedule_above_mps, section.schedule_CL_min) == (
        ds.vehicle.CL_schedule.slope, ds.vehicle.CL_schedule.above_mps, ds.vehicle.CL_schedule.CL_min)
    assert section.one_g_airspeed() == pytest.approx(ds.one_g_airspeed())
    from sitl.autopilot import InnerLoopConfig

    assert math.radians(section.roll_rate_max_dps) == pytest.approx(InnerLoopConfig().bank.max_roll_rate, rel=1e-3)
