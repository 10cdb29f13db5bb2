"""A JSBSim glider (the albatross by default) as a ``Plant``: real 6-DOF flight dynamics in the paper's wind shear.

One ``FGFDMExec`` loaded from this repository's ``jsbsim_models`` folder, the aircraft chosen by
name (``sitl.aircraft``: the XML, and the vehicle's held CL and loop settings from its table). Every physics
step the wind is set from the aircraft's current height with the ``sitl.wind`` profile
(``atmosphere/wind-north-fps = -W(z)``), so the shear acts through JSBSim's own
air-relative aerodynamics; the vehicle's inner loops fly the surfaces towards the bank
command while holding CL: JSBSim runs them itself, in C++ every frame, from the model's
systems file (``jsbsim_models/systems/albatross-inner-loops.xml``), with the gains of
``sitl.autopilot.InnerLoopConfig`` written into its properties at start-up. Reaching the sea
(z <= 0) ends the run: the plant freezes at its last state above the sea and never reports NaN.

With an ``air`` (``sitl.air.AirSpec``) beyond the paper's steady wind from the North, the
mean wind is a vector (scheduled, veering), the gusts are ``sitl.gusts``' 1-cosine gusts
(JSBSim's gust properties) and the turbulence is JSBSim's own MIL-F-8785C model (FGWinds,
seeded), its axes set right (see ``_apply_air``); without one, the original path runs.

``step`` runs at the physics rate (150 Hz under the bridge), so it does what JSBSim cannot
and nothing more: the bank command and the wind at the current height in, ``run()``, the
height out (the next wind, the sea). It touches JSBSim only through property nodes bound
once, and reads the rest of the state only when ``state()`` (or ``sideslip``) asks for it, or
when the glider is about to reach the sea (the state to freeze at). With gusts, which follow
the glider's position and airspeed, every step reads the whole state as before.
"""

from __future__ import annotations

import math
from typing import Any

from jsbsim_models.root import ALBATROSS, aircraft_file, load_fdm
from sitl.air import AirSpec, TurbulenceSpec
from sitl.aircraft import aircraft as aircraft_spec
from sitl.autopilot import InnerLoopConfig, SurfaceCommands, loop_properties
from sitl.gusts import GustTrack
from sitl.plants.base import InitialState, VehicleState
from sitl.plants.point_mass import SCALAR_OPS, GliderParams
from sitl.wind import WindProfile

FT = 0.3048  # m per ft
PSF = 47.880258889  # Pa per lbf/ft^2
SLUG = 14.593902937  # kg per slug
LBF = 4.4482216153  # N per lbf
G_PAPER = GliderParams.g  # the paper's g, for the load factor as the point mass reports it

# WGS84, for turning JSBSim's geodetic latitude/longitude into metres East/North.
_WGS84_A = 6378137.0
_WGS84_E2 = 6.69437999014e-3
#: A step that could end this close to the sea (m, from the last two heights) first reads the
#: state to freeze at; a glider moves far less than this in one step at any speed it flies.
SEA_AHEAD_M = 0.5
_isfinite = math.isfinite
_sin, _cos, _asin, _atan2, _hypot, _sqrt = math.sin, math.cos, math.asin, math.atan2, math.hypot, math.sqrt
_TWO_PI = 2 * math.pi


def _scalar_math_wind(wind: WindProfile):
    """W(z) as a float function (the profiles take an array namespace; math is fastest)."""
    return lambda z: float(wind.speed(z, xp=SCALAR_OPS))


class JSBSimGlider:
    """A glider in JSBSim (``aircraft``, the albatross by default), with its own bank and CL loops,
    stepped at ``dt``.

    ``CL_target`` is the CL its pitch loop holds (None: the vehicle's, ``sitl.aircraft``).
    ``loop_options`` are flat keyword overrides of ``sitl.autopilot.InnerLoopConfig`` and
    its gain classes (e.g. ``bank_to_rate=6.0``), over the vehicle's own settings
    (``sitl.aircraft.VEHICLES``), written into the loops' JSBSim properties. ``latitude_deg``/``longitude_deg`` place
    the origin of the paper's x/y on the globe (only the MAVLink position uses it).
    """

    def __init__(self, wind: WindProfile, initial: InitialState, dt: float = 1 / 120,
                 CL_target: float | None = None, *, latitude_deg: float = 0.0, longitude_deg: float = 0.0,
                 aircraft: str = ALBATROSS, air: AirSpec | None = None, **loop_options: object) -> None:
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if not initial.V > 0:
            raise ValueError(f"initial airspeed V must be > 0, got {initial.V}")
        if not initial.z > 0:
            raise ValueError(f"initial height z must be above the sea (> 0), got {initial.z}")
        aircraft_file(aircraft)  # clear error before JSBSim's own
        self.aircraft = aircraft_spec(aircraft)
        CL_target = self.aircraft.CL if CL_target is None else CL_target
        self.wind = wind
        self.dt = dt
        self.initial = initial
        self.loop_config = InnerLoopConfig.from_options(CL_target, **{**self.aircraft.vehicle.loop_options,
                                                                      **loop_options})
        #: the point mass of this airframe at the held CL (the start's path curvature)
        self.params = self.aircraft.glider_params(CL_target)
        self._W = _scalar_math_wind(wind)
        # The air beyond the paper's steady wind from the North (None: the original path, bit for bit)
        self.air = air if air is not None and not air.plain else None
        self._mean = self.air.mean if self.air is not None else None
        self._tracks = [GustTrack(g) for g in self.air.gusts] if self.air is not None else []
        self._turbulent = self.air is not None and self.air.turbulence is not None
        self._gust_enu = (0.0, 0.0, 0.0)
        self._air_set: tuple[float, ...] | None = None  # the wind-east and gust values last given to JSBSim
        chi = math.radians(self._mean.from_deg) if self._mean is not None else 0.0
        self._steady_direction = ((math.sin(chi), math.cos(chi)) if self._mean is not None and self._mean.steady
                                  else None)
        # wind-east and the gust properties change during the flight (else _set_wind set them for good:
        # a steady wind from the North has no East part, whatever the height)
        self._air_changes = self.air is not None and (self._steady_direction is None or chi != 0.0
                                                      or bool(self._tracks))
        self.ditch_reason: str | None = None
        self._ditch_time: float | None = None

        fdm = load_fdm(aircraft, dt)
        self.fdm = fdm
        for name, value in loop_properties(self.loop_config).items():
            fdm[name] = value
        fdm["ap/engaged"] = 0.0  # JSBSim's initialisation runs the flight control at dt 0: loops off
        self._lat0 = math.radians(latitude_deg)
        self._lon0 = math.radians(longitude_deg)
        # WGS84 radii of curvature at the origin's latitude (metres per radian at sea level)
        s = math.sin(self._lat0)
        w = math.sqrt(1 - _WGS84_E2 * s * s)
        self._meridian_radius = _WGS84_A * (1 - _WGS84_E2) / w ** 3
        self._normal_radius = _WGS84_A / w
        self._cos_lat0 = math.cos(self._lat0)
        self._set_initial_condition(initial)
        if not fdm.run_ic():
            raise RuntimeError(f"JSBSim run_ic failed for the {aircraft} initial condition")
        self._set_wind(initial.z)
        if self._turbulent:
            self._start_turbulence(self.air.turbulence)
        fdm["ap/engaged"] = 1.0  # the loops fly from the first step
        self._engaged = True
        self._bind_nodes()
        mass_kg = fdm["inertia/mass-slugs"] * SLUG
        self._lift_per_pascal = fdm["metrics/Sw-sqft"] * FT * FT / (mass_kg * G_PAPER)
        self._steps = 0  # the clock is steps * dt: no drift from summing dt
        self._t = 0.0
        self._sample()
        self._z_before = self._z  # the height one step earlier (the sea ahead, _advance)

    # ---- setup -------------------------------------------------------------------------
    def _set_initial_condition(self, s: InitialState) -> None:
        """Attitude and ground velocity such that the AIR-relative state is the paper's x0:
        wings level, no sideslip, alpha from the lift curve at CL_target."""
        fdm = self.fdm
        alpha = self.loop_config.cl_hold.alpha_from_lift_curve(self.loop_config.CL_target)
        wind_east, wind_north = self._mean_wind(0.0, s.z)
        air_north = s.V * math.cos(s.gamma) * math.sin(s.psi)
        air_east = s.V * math.cos(s.gamma) * math.cos(s.psi)
        air_down = -s.V * math.sin(s.gamma)
        # Initial pitch rate = the point-mass gamma-dot at this state, so both plants
        # start on the same path curvature.
        p = self.params
        lift_accel = 0.5 * p.rho * s.V ** 2 * p.wing_area * self.loop_config.CL_target / p.mass
        gamma_dot = (lift_accel - p.g * math.cos(s.gamma)) / s.V
        values = {
            "ic/lat-geod-rad": self._lat0,
            "ic/long-gc-rad": self._lon0,
            "ic/terrain-elevation-ft": 0.0,
            "ic/h-sl-ft": s.z / FT,
            "ic/phi-rad": 0.0,
            "ic/theta-rad": s.gamma + alpha,
            "ic/psi-true-rad": (math.pi / 2 - s.psi) % (2 * math.pi),
            # ground velocity = air velocity + wind (the paper's: wind_north = -W, wind_east = 0)
            "ic/vn-fps": (air_north + wind_north) / FT,
            "ic/ve-fps": (air_east + wind_east) / FT,
            "ic/vd-fps": air_down / FT,
            "ic/p-rad_sec": 0.0,
            "ic/q-rad_sec": gamma_dot,
            "ic/r-rad_sec": 0.0,
        }
        for name, value in values.items():
            fdm[name] = value
        # The IC's own wind (run_ic hands it to the atmosphere): magnitude first, then the
        # direction, which JSBSim's IC takes as where the wind blows TO (180 = South).
        # Ground velocity is kept, so the air-relative state stays the paper's x0.
        fdm["ic/vw-mag-fps"] = math.hypot(wind_north, wind_east) / FT
        fdm["ic/vw-dir-deg"] = ((180.0 if wind_north <= 0 else 0.0) if wind_east == 0.0
                                else math.degrees(math.atan2(wind_east, wind_north)) % 360.0)
        if (abs(fdm["ic/vw-north-fps"] * FT - wind_north) > 1e-6 or abs(fdm["ic/vw-east-fps"] * FT - wind_east) > 1e-6
                or abs(fdm["ic/vn-fps"] * FT - (air_north + wind_north)) > 1e-6):
            raise RuntimeError("JSBSim initial condition: wind or ground velocity not as set")

    def _mean_wind(self, t: float, z: float) -> tuple[float, float]:
        """(East, North) mean wind at (t, z): the paper's (0, -W(z)) or the scheduled, veering one."""
        if self._mean is None:
            return 0.0, -self._W(z)
        return self._mean.vector(t, z, xp=SCALAR_OPS)

    def _start_turbulence(self, spec: TurbulenceSpec) -> None:
        """JSBSim's own MIL-F-8785C model (FGWinds), at this spec's W20 (for ``marine`` 12.5 u*,
        ``sitl.marine_turbulence``) and with its own seeded generator."""
        record = spec.record()["jsbsim"]
        fdm = self.fdm
        fdm["atmosphere/randomseed"] = record["randomseed"]  # seed 0 mapped: JSBSim takes 0 as 1
        fdm["atmosphere/turb-type"] = record["turb_type"]
        fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = record["windspeed_at_20ft_AGL_fps"]
        fdm["atmosphere/turbulence/milspec/severity"] = record["severity"]

    def _set_wind(self, z: float) -> None:
        east, north = self._mean_wind(0.0, z)
        self.fdm["atmosphere/wind-north-fps"] = north / FT
        self.fdm["atmosphere/wind-east-fps"] = -east / FT if self._turbulent else east / FT
        self.fdm["atmosphere/wind-down-fps"] = 0.0
        if self._turbulent:
            self.fdm["atmosphere/gust-east-fps"] = 2.0 * east / FT

    def _bind_nodes(self) -> None:
        """Property nodes looked up once: the step reads and writes them without string lookups."""
        pm = self.fdm.get_property_manager()
        names = {
            "h": "position/h-sl-ft",
            "lat": "position/lat-geod-rad",
            "lon": "position/long-gc-rad",
            "phi": "attitude/phi-rad", "theta": "attitude/theta-rad", "psi": "attitude/psi-rad",
            "p": "velocities/p-rad_sec", "q": "velocities/q-rad_sec", "r": "velocities/r-rad_sec",
            "vn": "velocities/v-north-fps", "ve": "velocities/v-east-fps", "vd": "velocities/v-down-fps",
            "CL": "aero/function/CL",
            "qbar": "aero/qbar-psf",
            "wind_n": "atmosphere/wind-north-fps",
            "wind_e": "atmosphere/wind-east-fps",
            "wind_d": "atmosphere/wind-down-fps",
            "gust_n": "atmosphere/gust-north-fps",
            "gust_e": "atmosphere/gust-east-fps",
            "gust_d": "atmosphere/gust-down-fps",
            "turb_n": "atmosphere/turb-north-fps",
            "turb_e": "atmosphere/turb-east-fps",
            "turb_d": "atmosphere/turb-down-fps",
            "aileron": "fcs/aileron-cmd-rad", "elevator": "fcs/elevator-cmd-rad",
            "rudder": "fcs/rudder-cmd-rad",
            "bank": "ap/bank-cmd-rad",
            "engaged": "ap/engaged",
        }
        self._n = {}
        for key, name in names.items():
            node = pm.get_node(name)
            if node is None:
                raise RuntimeError(f"JSBSim property {name!r} missing from the {self.aircraft.name} model")
            self._n[key] = node
        h, lat, lon, phi, theta, psi, p, q, r, vn, ve, vd, CL, qbar = (self._n[k].get_double_value for k in (
            "h", "lat", "lon", "phi", "theta", "psi", "p", "q", "r", "vn", "ve", "vd", "CL", "qbar"))

        def read() -> tuple[float, ...]:
            """The JSBSim state this plant reports, in the order ``_unpack`` takes it."""
            return (h(), lat(), lon(), phi(), theta(), psi(), p(), q(), r(), vn(), ve(), vd(), CL(), qbar())

        self._read = read
        self._read_h = h
        self._read_turbulence = tuple(self._n[k].get_double_value for k in ("turb_n", "turb_e", "turb_d"))
        self._set_air = tuple(self._n[k].set_double_value for k in ("wind_e", "gust_n", "gust_e", "gust_d"))
        self._set_wind_north = self._n["wind_n"].set_double_value
        self._set_bank = self._n["bank"].set_double_value
        self._set_surfaces = tuple(self._n[k].set_double_value for k in ("aileron", "elevator", "rudder"))
        self._read_surfaces = tuple(self._n[k].get_double_value for k in ("aileron", "elevator", "rudder"))
        self._run = self.fdm.run
        self._specific = tuple(pm.get_node(n).get_double_value for n in (
            "forces/fbx-total-lbs", "forces/fby-total-lbs", "forces/fbz-total-lbs", "inertia/mass-slugs"))

    # ---- the Plant protocol ------------------------------------------------------------
    @property
    def t(self) -> float:
        return self._t

    @property
    def ditched(self) -> bool:
        return self._ditch_time is not None

    @property
    def ditch_time(self) -> float | None:
        return self._ditch_time

    @property
    def sideslip(self) -> float:
        """Air-relative sideslip angle beta (rad, > 0 with the relative wind from the right)."""
        if self._state is None:
            self._unpack_now()
        return self._beta

    def step(self, bank_command: float) -> None:
        """Set the bank command and the wind at the current height, advance JSBSim one dt (its
        inner loops fly the surfaces)."""
        if self._ditch_time is not None:
            return
        if self.fdm is None:
            raise RuntimeError("JSBSimGlider.step() after close()")
        if not _isfinite(bank_command):
            raise ValueError(f"bank command must be finite, got {bank_command}")
        if not self._engaged:
            self._engage(True)
        self._set_bank(bank_command)
        self._advance()

    def step_surfaces(self, aileron: float, elevator: float, rudder: float) -> None:
        """One dt with the surfaces commanded from outside (rad, this model's signs), the inner
        loops off: what ArduPlane flies through the JSON physics backend (sitl.bridge.json_loop)."""
        if self._ditch_time is not None:
            return
        if self.fdm is None:
            raise RuntimeError("JSBSimGlider.step() after close()")
        if self._engaged:
            self._engage(False)
        for setter, value in zip(self._set_surfaces, (aileron, elevator, rudder)):
            setter(value)
        self._advance()

    def surface_commands(self) -> SurfaceCommands:
        """The surfaces commanded in the latest step (rad): by the inner loops, or from outside."""
        return SurfaceCommands(*(get() for get in self._read_surfaces))

    def specific_force_body(self) -> tuple[float, float, float]:
        """What an accelerometer at the CG reads (body axes, m/s^2): the non-gravitational forces
        (aerodynamic and ground; JSBSim adds gravity on its own) over the mass; about
        (0, 0, -9.81) in level flight."""
        fx, fy, fz, m = (f() for f in self._specific)
        k = LBF / (m * SLUG)
        return fx * k, fy * k, fz * k

    def _engage(self, on: bool) -> None:
        self._n["engaged"].set_double_value(1.0 if on else 0.0)
        self._engaged = on

    def _advance(self) -> None:
        """The wind at the current height (and time) into JSBSim, one ``run()``, the new height."""
        z = self._z
        if self._tracks:  # gusts follow the glider: the whole state every step
            self._set_wind_north(self._wind_north / FT)  # at the current height, from _unpack
            self._apply_air()
            self._run()
            self._steps += 1
            t = self._steps * self.dt
            raw = self._read()
            if not math.isfinite(sum(raw)):  # any NaN or inf poisons the sum
                self._end(t, "non-finite JSBSim state")
            elif raw[0] <= 0.0:
                self._end(t, "touched the sea (z <= 0)")
            else:
                self._raw, self._raw_steps = raw, self._steps
                self._t = t
                self._unpack(raw)
            return
        if self._mean is None:  # the paper's wind from the North
            self._set_wind_north(-self._W(z) / FT)
        else:
            east, north = self._mean_at(self._steps * self.dt, z)
            self._set_wind_north(north / FT)
            if self._air_changes:
                self._wind_mean_east = east
                self._apply_air()
        if z + 2.0 * (z - self._z_before) < SEA_AHEAD_M and self._raw_steps != self._steps:
            # the sea may be reached in this step: keep the state to freeze at
            self._raw, self._raw_steps = self._read(), self._steps
        self._run()
        self._steps += 1
        t = self._steps * self.dt
        h = self._read_h()
        if h > 0.0:
            self._z_before, self._z = z, h * FT
            self._t = t
            self._state = None  # read and built when state() asks
        else:
            self._end(t, "touched the sea (z <= 0)" if h <= 0.0 else "non-finite JSBSim state")

    def state(self) -> VehicleState:
        if self._state is None:
            self._unpack_now()
        return self._state

    def close(self) -> None:
        self.fdm = None
        self._n = {}
        self._read = self._run = self._read_h = None
        self._set_wind_north = self._set_bank = None
        self._set_air = self._set_surfaces = self._read_surfaces = self._read_turbulence = self._specific = ()

    # ---- internals ---------------------------------------------------------------------
    def _mean_at(self, t: float, z: float) -> tuple[float, float]:
        """(East, North) mean wind at (t, z) of an air beyond the paper's: a steady profile turned, or scheduled."""
        z = z if z > 0.0 else 0.0
        if self._steady_direction is not None:  # a steady wind from any direction: the profile turned
            W = self._W(z)
            return -W * self._steady_direction[0], -W * self._steady_direction[1]
        return self._mean.vector(t, z, xp=SCALAR_OPS)

    def _apply_air(self) -> None:
        """The step's wind beyond the North component: the mean wind's East part, the gusts,
        then the gusts advanced to the end of the step.

        JSBSim points its turbulence's u axis at the azimuth -psiw instead of psiw (FGWinds::
        Turbulence rotates NED by (cos, -sin; sin, cos) of psiw = atan2(wind east, wind north));
        with turbulence on, the steady wind is therefore given to JSBSim mirrored East-West
        (its psiw is then minus the true one, so u lies along the true wind) and the East
        difference is added as a steady gust: the total wind is unchanged.
        """
        gE, gN, gU = self._gust_enu
        east = self._wind_mean_east
        values = ((-east / FT, gN / FT, (gE + 2.0 * east) / FT, -gU / FT) if self._turbulent
                  else (east / FT, gN / FT, gE / FT, -gU / FT))
        if values != self._air_set:  # a steady wind without gusts sets them once
            for setter, value in zip(self._set_air, values):
                setter(value)
            self._air_set = values
        if self._tracks:
            x, y = self._position_xy()
            for track in self._tracks:
                track.advance(self._t, x, y, self._V, self.dt)

    def _end(self, t: float, reason: str) -> None:
        """Ditch: freeze at the last state read above the sea (never a NaN or negative z): the
        step before, which ``_advance`` read when the sea came within reach of a step."""
        self._ditch_time = t
        self.ditch_reason = reason
        self._t = self._raw_steps * self.dt
        self._unpack(self._raw)  # the state at the last time above the sea
        self._t = t  # the clock stops at the ditch

    def _sample(self) -> None:
        self._raw, self._raw_steps = self._read(), self._steps
        self._unpack(self._raw)

    def _unpack_now(self) -> None:
        """The whole state of this step, read now (nothing has run since the step)."""
        raw = self._read()
        if not math.isfinite(sum(raw)):
            self._end(self._t, "non-finite JSBSim state")
            return
        self._raw, self._raw_steps = raw, self._steps
        self._unpack(raw)

    def _unpack(self, raw: tuple[float, ...]) -> None:
        """JSBSim's state (ft, ft/s, rad) to SI, plus the air-relative V, alpha, beta and the wind:
        the ``VehicleState`` at ``self._t`` (``_state``) and what the step needs (height, airspeed,
        sideslip, position). One function with its intermediates in locals: it runs every frame."""
        h_ft, lat, lon, phi, theta, psi, p, q, r, vn, ve, vd, CL, qbar_psf = raw
        self._lat, self._lon = lat, lon
        self._z = z = h_ft * FT
        vn, ve, vd = vn * FT, ve * FT, vd * FT
        if self.air is None:
            self._wind_north = wind_north = -self._W(z) if z > 0 else -self._W(0.0)
            wind_east = 0.0
            # air-relative velocity, NED, then in body axes for alpha/beta
            an, ae, ad = vn - wind_north, ve, vd
        else:
            an, ae, ad = self._air_relative(z, vn, ve, vd)
            wind_north, wind_east = self._wind_total[0], self._wind_total[1]
        self._V = V = _sqrt(an * an + ae * ae + ad * ad)
        sph, cph = _sin(phi), _cos(phi)
        sth, cth = _sin(theta), _cos(theta)
        sps, cps = _sin(psi), _cos(psi)
        u = cth * cps * an + cth * sps * ae - sth * ad
        v = (sph * sth * cps - cph * sps) * an + (sph * sth * sps + cph * cps) * ae + sph * cth * ad
        w = (cph * sth * cps + sph * sps) * an + (cph * sth * sps - sph * cps) * ae + cph * cth * ad
        self._beta = _asin(max(-1.0, min(1.0, v / V))) if V > 0 else 0.0
        north_radius = self._meridian_radius + z
        east_radius = (self._normal_radius + z) * self._cos_lat0
        initial = self.initial
        self._state = VehicleState(
            self._t, initial.x + (lon - self._lon0) * east_radius, initial.y + (lat - self._lat0) * north_radius, z, V,
            _atan2(-ad, _hypot(an, ae)), _atan2(an, ae), phi, theta, psi % _TWO_PI, p, q, r, vn, ve, vd,
            wind_north, wind_east, _atan2(w, u), CL,
            CL * qbar_psf * PSF * self._lift_per_pascal)  # L / (m g) from JSBSim's own CL and qbar (the paper's g)

    def _air_relative(self, z: float, vn: float, ve: float, vd: float) -> tuple[float, float, float]:
        """The total wind at the glider (mean at this height and time, gusts, JSBSim's last
        turbulence sample) and the air-relative velocity (NED, m/s) it leaves."""
        east, north = self._mean_at(self._steps * self.dt, z)
        self._wind_north, self._wind_mean_east = north, east
        wn, we, wd = north, east, 0.0
        if self._tracks:
            gE = gN = gU = 0.0
            for track in self._tracks:
                e, n, u = track.value()
                gE, gN, gU = gE + e, gN + n, gU + u
            self._gust_enu = (gE, gN, gU)
            wn, we, wd = wn + gN, we + gE, -gU
        if self._turbulent:
            tn, te, td = self._read_turbulence
            wn, we, wd = wn + tn() * FT, we + te() * FT, wd + td() * FT
        self._wind_total = (wn, we, wd)
        return vn - wn, ve - we, vd - wd

    def _position_xy(self) -> tuple[float, float]:
        north_radius = self._meridian_radius + self._z
        east_radius = (self._normal_radius + self._z) * self._cos_lat0
        return (self.initial.x + (self._lon - self._lon0) * east_radius,
                self.initial.y + (self._lat - self._lat0) * north_radius)


def turbulence_series(spec: TurbulenceSpec, height_m: float, airspeed_mps: float, seconds: float,
                      dt: float = 1 / 150, from_deg: float = 0.0, wind: WindProfile | None = None) -> Any:
    """JSBSim's own turbulence model sampled at a fixed height and airspeed, shape (n, 3):
    (u, v, w) in the low-altitude model's axes (u along where the mean wind blows, v to its
    right, w down; m/s), one row per JSBSim step of ``dt``.

    The glider is frozen where it starts (JSBSim's four integrators set to none), so the
    model's height and airspeed stay put and only FGWinds runs as it does in flight; the
    steady wind (``wind``, default the paper's logistic, from ``from_deg``) is given to
    JSBSim as the glider gives it, so this also checks the axes the glider's workaround sets.
    """
    import numpy as np

    from sitl.air import AirSpec
    from sitl.wind import LogisticWind, MeanWind

    profile = wind if wind is not None else LogisticWind()
    glider = JSBSimGlider(profile, InitialState(0.0, 0.0, height_m, airspeed_mps, 0.0, 0.3), dt=dt,
                          air=AirSpec(MeanWind(profile, from_deg), turbulence=spec))
    try:
        fdm = glider.fdm
        for name in ("rate/rotational", "rate/translational", "position/rotational", "position/translational"):
            fdm[f"simulation/integrator/{name}"] = 0  # eNone: the state is not integrated
        north, east, down = glider._read_turbulence
        run = fdm.run
        steps = int(round(seconds / dt))
        out = np.empty((steps, 3))
        for i in range(steps):
            run()
            out[i] = north(), east(), down()
    finally:
        glider.close()
    out *= FT
    beta = math.radians(from_deg) + math.pi  # where the mean wind blows TO
    cb, sb = math.cos(beta), math.sin(beta)
    return np.column_stack((cb * out[:, 0] + sb * out[:, 1], -sb * out[:, 0] + cb * out[:, 1], out[:, 2]))
