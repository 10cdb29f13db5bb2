"""The JSBSim albatross: the paper's numbers in the XML, the wind through JSBSim, the state, the sea."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from jsbsim_models.root import ROOT, aircraft_file
from sitl.autopilot import AirframeMeasurements, InnerLoopConfig
from sitl.autopilot.probe import LoopProbe
from sitl.plants.base import InitialState
from sitl.plants.jsbsim_glider import FT, PSF, JSBSimGlider
from sitl.plants.point_mass import GliderParams
from sitl.wind import CalmAir, LogisticWind, LogarithmicWind

SQFT = FT * FT


def glide(z=300.0, psi=0.0) -> InitialState:
    p = GliderParams()
    return InitialState(3.0, -4.0, z, p.glide_speed(), -math.atan(1 / p.glide_ratio()), psi)


def test_model_is_loaded_from_the_repository_with_the_papers_numbers():
    assert aircraft_file().parent.parent.parent == ROOT
    g = JSBSimGlider(CalmAir(), glide())
    f = g.fdm
    assert f.get_root_dir().rstrip("/") == str(ROOT)
    assert f["inertia/mass-slugs"] * 14.593902937 == pytest.approx(8.5, rel=1e-6)
    assert f["metrics/Sw-sqft"] * SQFT == pytest.approx(0.65, rel=1e-6)
    assert f["metrics/bw-ft"] * FT == pytest.approx(3.4, rel=1e-6)
    assert f.get_propulsion().get_num_engines() == 0
    g.close()


def test_the_xml_states_si_units_and_says_where_numbers_come_from():
    text = aircraft_file().read_text()
    root = ET.fromstring(text)
    assert root.find("metrics/wingarea").get("unit") == "M2"
    assert root.find("mass_balance/emptywt").get("unit") == "KG"
    assert root.find("mass_balance/ixx").get("unit") == "KG*M2"
    for phrase in ("0.033 + 0.019 CL^2", "strip theory", "body/fuselage 5.6 kg", "Helmbold"):
        assert phrase in text


def polar_error_through_a_manoeuvre(g, CD0: float, K: float) -> tuple[float, float]:
    """(the largest |CD - (CD0 + K CL^2)|, the range of CL probed) over 4 s of rolling, CL the
    actual lift coefficient; the glider is closed after."""
    f = g.fdm
    CLs, errors = [], []
    for i in range(int(4 / g.dt)):
        g.step(0.8 * math.sin(3 * g.t))
        if i % 6 == 0:
            qS = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
            CL = f["aero/force/lift"] / qS
            CD = f["aero/force/drag"] / qS
            CLs.append(CL)
            errors.append(abs(CD - (CD0 + K * CL * CL)))
    g.close()
    return max(errors), max(CLs) - min(CLs)


def test_drag_polar_holds_at_every_CL_the_glider_flies():
    """CD = 0.033 + 0.019 CL^2 with CL the actual lift coefficient, through a manoeuvre."""
    error, CL_range = polar_error_through_a_manoeuvre(JSBSimGlider(CalmAir(), glide()), 0.033, 0.019)
    assert error < 1e-9
    assert CL_range > 0.1  # the polar was probed over a range of CL


def lift_curve() -> tuple[np.ndarray, np.ndarray]:
    root = ET.fromstring(aircraft_file().read_text())
    for function in root.iter("function"):
        if function.get("name") == "aero/function/CL-wing-body":
            rows = np.array([[float(v) for v in line.split()]
                             for line in function.find("table/tableData").text.strip().splitlines()])
            return rows[:, 0], rows[:, 1]
    raise AssertionError("no lift curve in the albatross XML")


def test_lift_curve_slope_and_stall():
    alpha, CL = lift_curve()
    linear = (alpha >= -0.2) & (alpha <= 0.2)
    slope, CL0 = np.polyfit(alpha[linear], CL[linear], 1)
    assert slope == pytest.approx(5.5, rel=1e-6) and CL0 == pytest.approx(0.45)
    assert CL.max() == pytest.approx(1.8) and alpha[CL.argmax()] == pytest.approx(0.28)
    assert np.interp(0.4, alpha, CL) < 1.5  # stalled beyond CLmax
    # the paper's CL = 1.5 lies on the linear part, 0.3 below CLmax
    assert np.interp(1.5, CL[linear], alpha[linear]) == pytest.approx((1.5 - 0.45) / 5.5)


@pytest.mark.parametrize("wind", [LogisticWind(), LogarithmicWind()])
def test_initial_air_relative_state_is_the_papers_x0(wind):
    x0 = InitialState(-16.0, 15.0, 10.0, 14.0, -0.3, 0.4)
    g = JSBSimGlider(wind, x0)
    s = g.state()
    assert (s.t, s.x, s.y, s.z) == pytest.approx((0.0, -16.0, 15.0, 10.0), abs=1e-6)
    assert (s.V, s.gamma, s.psi) == pytest.approx((14.0, -0.3, 0.4), abs=1e-6)
    W = float(wind.speed(10.0))
    assert s.wind_north == pytest.approx(-W)
    assert s.v_north == pytest.approx(14.0 * math.cos(-0.3) * math.sin(0.4) - W, abs=1e-6)
    assert s.v_east == pytest.approx(14.0 * math.cos(-0.3) * math.cos(0.4), abs=1e-6)
    # JSBSim's own air data agree: the wind is inside JSBSim, not only in our bookkeeping
    assert g.fdm["velocities/vt-fps"] * FT == pytest.approx(14.0, abs=1e-6)
    assert g.fdm["aero/beta-rad"] == pytest.approx(0.0, abs=1e-9)
    assert s.CL == pytest.approx(1.5, abs=0.02)
    assert s.yaw == pytest.approx(math.pi / 2 - 0.4)
    g.close()


def test_wind_is_set_every_step_from_the_altitude():
    wind = LogisticWind()
    g = JSBSimGlider(wind, InitialState(0, 0, 6.5, 14.0, -0.3, 1.0))
    node = g.fdm.get_property_manager().get_node("atmosphere/wind-north-fps")
    seen = []
    for _ in range(120):
        z_before = g.state().z
        g.step(0.0)
        seen.append((node.get_double_value() * FT, -float(wind.speed(z_before))))
    winds = np.array(seen)
    assert np.allclose(winds[:, 0], winds[:, 1], atol=1e-9)
    assert winds[:, 0].max() - winds[:, 0].min() > 1.0  # it flew through the shear
    g.close()


def test_uniform_wind_changes_the_ground_track_but_not_the_air_relative_flight():
    """Aerodynamics are air-relative: a uniform wind (logistic far above zm) is invisible
    to V, gamma, bank, and shows up only as drift of W per second in the ground track."""
    start = glide(z=300.0, psi=0.3)
    calm = JSBSimGlider(CalmAir(), start)
    windy = JSBSimGlider(LogisticWind(), start)
    for _ in range(int(3 / calm.dt)):
        c = 0.5 * math.sin(2 * calm.t)
        calm.step(c)
        windy.step(c)
    a, b = calm.state(), windy.state()
    assert (b.V, b.gamma, b.psi, b.roll, b.z) == pytest.approx((a.V, a.gamma, a.psi, a.roll, a.z), abs=2e-3)
    assert b.y - a.y == pytest.approx(-7.8 * a.t, rel=1e-3)
    assert b.x == pytest.approx(a.x, abs=0.05)


def test_state_is_complete_finite_and_consistent():
    g = JSBSimGlider(LogisticWind(), InitialState(0, 0, 20.0, 14.0, 0.0, 0.0))
    for _ in range(int(2 / g.dt)):
        g.step(math.radians(30))
    s = g.state()
    assert all(math.isfinite(v) for v in vars(s).values())
    assert s.t == pytest.approx(2.0, abs=1e-9)
    # air-relative path angles recomputed from the ground velocity and the wind
    an, ae, ad = s.v_north - s.wind_north, s.v_east, s.v_down
    assert s.V == pytest.approx(math.sqrt(an * an + ae * ae + ad * ad))
    assert s.gamma == pytest.approx(math.atan2(-ad, math.hypot(an, ae)))
    assert s.psi == pytest.approx(math.atan2(an, ae))
    assert s.roll == pytest.approx(math.radians(30), abs=math.radians(3))
    assert s.load_factor == pytest.approx(s.CL * g.fdm["aero/qbar-psf"] * PSF * 0.65 / (8.5 * 9.8), rel=1e-6)
    assert 0.5 < s.load_factor < 2.0 and 0 <= s.yaw < 2 * math.pi
    assert abs(g.sideslip) < math.radians(3)
    g.close()


def test_touching_the_sea_ends_the_run_cleanly():
    g = JSBSimGlider(LogisticWind(), InitialState(0, 0, 3.0, 14.0, -0.5, 0.0))
    for _ in range(int(5 / g.dt)):
        g.step(0.0)
        if g.ditched:
            break
    assert g.ditched and g.ditch_time is not None and 0 < g.ditch_time < 2
    assert "sea" in g.ditch_reason
    frozen = g.state()
    assert frozen.z > 0 and all(math.isfinite(v) for v in vars(frozen).values())
    for _ in range(10):
        g.step(0.5)
    assert g.t == pytest.approx(g.ditch_time) and g.state() == frozen
    g.close()


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="bank_to_rat"):
        JSBSimGlider(CalmAir(), glide(), bank_to_rat=3.0)
    with pytest.raises(ValueError, match="CL_target"):
        JSBSimGlider(CalmAir(), glide(), CL_target=2.5)
    with pytest.raises(ValueError, match="height"):
        JSBSimGlider(CalmAir(), InitialState(0, 0, -1.0, 12.0, 0.0, 0.0))
    with pytest.raises(FileNotFoundError, match="nosuchplane"):
        JSBSimGlider(CalmAir(), glide(), aircraft="nosuchplane")
    g = JSBSimGlider(CalmAir(), glide())
    with pytest.raises(ValueError, match="bank command"):
        g.step(float("nan"))
    g.close()


def test_inner_loops_sense_the_state_before_the_step():
    """JSBSim's loops, in the step from frame k to k + 1, sense frame k: the attitude and rates the
    plant reported before the step and JSBSim's air data of that frame (what the Python loops
    sensed before they moved into the model). Their surfaces equal, bit for bit, those of the
    same loops fed those numbers on a frozen airframe."""
    g = JSBSimGlider(LogisticWind(), InitialState(0, 0, 8.0, 14.0, -0.05, 1.0), dt=1 / 150)
    twin = LoopProbe(InnerLoopConfig.from_options(1.5), g.dt)
    f = g.fdm
    for _ in range(int(1.5 / g.dt)):
        s = g.state()
        command = 0.6 * math.sin(3 * g.t)
        lift_n = s.CL * f["aero/qbar-psf"] * f["metrics/Sw-sqft"] * 4.4482216153  # the XML's own order
        expected = twin.step(command, AirframeMeasurements(
            roll=s.roll, pitch=s.pitch, p=s.p, q=s.q, r=s.r, alpha=f["aero/alpha-rad"], beta=f["aero/beta-rad"],
            airspeed=f["velocities/vt-fps"] * 0.3048, CL=s.CL,
            load_factor=lift_n / (f["inertia/mass-slugs"] * 14.593902937 * 9.8)))
        g.step(command)
        assert g.surface_commands() == expected  # bitwise: same loops on the same numbers
        # the state's own air data (the wind at the glider's height now) agree with JSBSim's
        assert s.alpha == pytest.approx(f["ap/meas/alpha-rad"], abs=2e-3)
    assert twin.alpha_command == f["ap/alpha-cmd-rad"]
    g.close()
    twin.close()


def test_the_surfaces_come_from_outside_with_the_loops_off():
    g = JSBSimGlider(CalmAir(), glide())
    g.step_surfaces(0.1, -0.05, 0.02)
    c = g.surface_commands()
    assert (c.aileron, c.elevator, c.rudder) == (0.1, -0.05, 0.02)
    g.step(0.3)  # back on its own loops
    assert g.surface_commands().aileron != 0.1
    g.close()
