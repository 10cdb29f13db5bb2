"""tlog decoding and the figures: a point-mass flight written as a real tlog with pymavlink,
read back and compared with the plant's own state; `sitl plot` on it."""

from __future__ import annotations

import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.plants.base import InitialState
from sitl.plants.point_mass_vehicle import PointMassVehicle
from sitl.run.figures import FIGURE_FILES
from sitl.run.tlog_reader import (EARTH_RADIUS_M, TlogError, bank, energies, load_factor,
                                  position_enu, read_tlog)
from sitl.wind import LogisticWind

LAT0, LON0 = 50.0, -5.0
ROOT = Path(__file__).resolve().parents[1]


def synthetic_tlog(path: Path, duration_s: float = 4.0, rate_hz: float = 50.0,
                   local_position: bool = False, z0: float = 10.0,
                   home_height: float = 0.0) -> dict:
    """Fly the point mass under a sinusoidal bank; log vehicle ticks (ATTITUDE last) and the
    companion's setpoints as a tlog (heights relative to a home ``home_height`` above the
    sea). Returns the plant's truth at each tick."""
    vehicle = PointMassVehicle(LogisticWind(), InitialState(-16.0, 15.0, z0, 14.0, -0.2, -0.1), dt=1e-3)
    ap = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    comp = mavlink.MAVLink(None, srcSystem=1, srcComponent=191)
    steps_per_tick = round(1.0 / rate_hz / vehicle.dt)
    truth = {k: [] for k in ("t", "z", "V", "x", "y", "roll", "cmd", "n")}
    wall = 1.7e9
    ticks = int(duration_s * rate_hz)
    command = 0.0
    with open(path, "wb") as f:
        def put(conn, msg):
            nonlocal wall
            wall += 1e-4
            f.write(struct.pack(">Q", int(wall * 1e6)) + msg.pack(conn))

        for k in range(ticks + 1):
            s = vehicle.state()
            ms = int(round(s.t * 1000))
            if k % 50 == 0:
                put(ap, ap.heartbeat_encode(1, 3, 0, 15, 4))
                put(comp, comp.heartbeat_encode(18, 8, 0, 0, 4))
            lat = LAT0 + math.degrees(s.y / EARTH_RADIUS_M)
            lon = LON0 + math.degrees(s.x / (EARTH_RADIUS_M * math.cos(math.radians(LAT0))))
            put(ap, ap.vfr_hud_encode(s.V, s.ground_speed, 0, 0, s.z, s.climb_rate))
            put(ap, ap.global_position_int_encode(ms, int(round(lat * 1e7)), int(round(lon * 1e7)),
                                                  int(s.z * 1000), int((s.z - home_height) * 1000), int(round(s.v_north * 100)),
                                                  int(round(s.v_east * 100)), int(round(s.v_down * 100)), 0))
            if local_position:
                put(ap, ap.local_position_ned_encode(ms, s.y, s.x, -s.z, s.v_north, s.v_east, s.v_down))
            put(ap, ap.nav_controller_output_encode(math.degrees(command), 0, 0, 0, 0, 0, 0, 0))
            put(ap, ap.attitude_encode(ms, s.roll, s.pitch, s.yaw, s.p, s.q, s.r))
            for name, value in (("t", s.t), ("z", s.z - home_height), ("V", s.V), ("x", s.x), ("y", s.y),
                                ("roll", s.roll), ("n", s.load_factor)):
                truth[name].append(value)
            command = 0.5 * math.sin(1.0 * s.t)
            truth["cmd"].append(command)
            q = [math.cos(command / 2), math.sin(command / 2), 0.0, 0.0]
            put(comp, comp.set_attitude_target_encode(ms, 1, 1, 198, q, 0, 0, 0, 0))
            if k < ticks:
                for _ in range(steps_per_tick):
                    vehicle.step(command)
    return {k: np.array(v) for k, v in truth.items()}


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    path = tmp_path_factory.mktemp("tlog") / "flight.tlog"
    truth = synthetic_tlog(path)
    return path, truth, read_tlog(path)


def test_vehicle_is_the_autopilot_and_times_are_the_vehicle_clock(flight):
    _, truth, log = flight
    assert log.vehicle_sysid == 1
    att = log.get("ATTITUDE")
    np.testing.assert_allclose(att.t, truth["t"] - truth["t"][0], atol=1e-3)
    # VFR_HUD has no time field: it is stamped with the ATTITUDE that ends its tick
    np.testing.assert_allclose(log.get("VFR_HUD").t, att.t)


def test_energy_uses_airspeed_and_relative_alt(flight):
    _, truth, log = flight
    e = energies(log)
    np.testing.assert_allclose(e["z"], truth["z"], atol=1.5e-3)
    np.testing.assert_allclose(e["V"], truth["V"], rtol=1e-6)
    np.testing.assert_allclose(e["TE"], truth["z"] + truth["V"] ** 2 / (2 * 9.8), atol=2e-3)


def test_position_from_lat_lon_relative_to_first_fix(flight):
    _, truth, log = flight
    pos = position_enu(log)
    assert pos["source"] == "GLOBAL_POSITION_INT"
    np.testing.assert_allclose(pos["east"], truth["x"] - truth["x"][0], atol=0.05)
    np.testing.assert_allclose(pos["north"], truth["y"] - truth["y"][0], atol=0.05)


def test_position_prefers_local_position_ned(tmp_path):
    path = tmp_path / "lp.tlog"
    truth = synthetic_tlog(path, duration_s=1.0, local_position=True)
    pos = position_enu(read_tlog(path))
    assert pos["source"] == "LOCAL_POSITION_NED"
    np.testing.assert_allclose(pos["east"], truth["x"], atol=1e-3)
    np.testing.assert_allclose(pos["north"], truth["y"], atol=1e-3)


def test_commanded_and_flown_bank(flight):
    _, truth, log = flight
    b = bank(log)
    np.testing.assert_allclose(b["flown"][1], truth["roll"], atol=1e-6)
    np.testing.assert_allclose(b["setpoint"][1], truth["cmd"], atol=1e-6)
    # nav_roll is the previous command, in whole centidegrees of precision (float deg)
    np.testing.assert_allclose(b["nav_roll"][1][1:], truth["cmd"][:-1], atol=1e-5)


def test_load_factor_from_ground_velocity(flight):
    _, truth, log = flight
    t, n, source = load_factor(log)
    assert source.startswith("GLOBAL_POSITION_INT")
    inner = slice(5, -5)
    # |L + D| / mg from the kinematics against the plant's L / mg (D/L is 5 %: +0.13 %)
    err = np.abs(n[inner] - truth["n"][inner])
    assert np.median(err) < 0.05 and err.max() < 0.25


def test_plot_cli_writes_the_figures(flight, tmp_path):
    path, _, _ = flight
    out = tmp_path / "fig"
    proc = subprocess.run([sys.executable, "-m", "sitl", "plot", str(path), "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    for name in FIGURE_FILES:
        png = out / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_not_a_tlog_is_a_clear_error(tmp_path):
    bad = tmp_path / "noise.tlog"
    bad.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(TlogError):
        read_tlog(bad)
    proc = subprocess.run([sys.executable, "-m", "sitl", "plot", str(bad), "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "error:" in proc.stderr
