"""The JSBSim albatross glider as a ``Plant``: real 6-DOF flight dynamics in the paper's wind shear.

One ``FGFDMExec`` loaded from this repository's ``jsbsim_models`` folder. Every physics
step the wind is set from the aircraft's current height with the ``sitl.wind`` profile
(``atmosphere/wind-north-fps = -W(z)``), so the shear acts through JSBSim's own
air-relative aerodynamics; the vehicle's inner loops (``sitl.autopilot``) then fly the
surfaces towards the bank command while holding CL. Reaching the sea (z <= 0) ends the
run: the plant freezes at its last state above the sea and never reports NaN.

With an ``air`` (``sitl.air.AirSpec``) beyond the paper's steady wind from the North, the
mean wind is a vector (scheduled, veering), the gusts are ``sitl.gusts``' 1-cosine gusts
(JSBSim's gust properties) and the turbulence is JSBSim's own MIL-F-8785C model (FGWinds,
seeded), its axes set right (see ``_apply_air``); without one, the original path runs.

``step`` runs at the physics rate (150 Hz under the bridge), so it touches JSBSim only
through property nodes bound once, hands the loops plain floats, and builds the
``VehicleState`` only when ``state()`` asks for it.
"""

from __future__ import annotations

import math
from typing import Any

from jsbsim_models.root import ALBATROSS, ROOT, aircraft_file
from sitl.air import AirSpec, TurbulenceSpec
from sitl.autopilot import InnerLoopConfig, InnerLoops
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


def _scalar_math_wind(wind: WindProfile):
    """W(z) as a float function (the profiles take an array namespace; math is fastest)."""
    return lambda z: float(wind.speed(z, xp=SCALAR_OPS))


class JSBSimGlider:
    """The albatross in JSBSim, with its own bank and CL loops, stepped at ``dt``.

    ``loop_options`` are flat keyword overrides of ``sitl.autopilot.InnerLoopConfig`` and
    its gain classes (e.g. ``bank_to_rate=6.0``). ``latitude_deg``/``longitude_deg`` place
    the origin of the paper's x/y on the globe (only the MAVLink position uses it).
    """

    def __init__(self, wind: WindProfile, initial: InitialState, dt: float = 1 / 120,
                 CL_target: float = 1.5, *, latitude_deg: float = 0.0, longitude_deg: float = 0.0,
                 aircraft: str = ALBATROSS, air: AirSpec | None = None, **loop_options: object) -> None:
        import jsbsim  # heavy: imported only when a JSBSim plant is built

        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if not initial.V > 0:
            raise ValueError(f"initial airspeed V must be > 0, got {initial.V}")
        if not initial.z > 0:
            raise ValueError(f"initial height z must be above the sea (> 0), got {initial.z}")
        self.wind = wind
        self.dt = dt
        self.initial = initial
        self.loops = InnerLoops(InnerLoopConfig.from_options(CL_target, **loop_options), dt)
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

        aircraft_file(aircraft)  # clear error before JSBSim's own
        jsbsim.FGJSBBase().debug_lvl = 0
        fdm = jsbsim.FGFDMExec(str(ROOT))
        fdm.set_debug_level(0)
        fdm.set_aircraft_path("aircraft")
        fdm.set_engine_path("engine")
        fdm.set_systems_path("systems")
        if not fdm.load_model(aircraft):
            raise RuntimeError(f"JSBSim could not load aircraft {aircraft!r} from {ROOT}")
        fdm.set_dt(dt)
        self.fdm = fdm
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
            raise RuntimeError("JSBSim run_ic failed for the albatross initial condition")
        self._set_wind(initial.z)
        if self._turbulent:
            self._start_turbulence(self.air.turbulence)
        # JSBSim's alpha-dot is right at t = 0 (the IC holds the wind); air-relative after.
        self._alphadot_jsbsim0 = fdm["aero/alphadot-rad_sec"]
        self._bind_nodes()
        mass_kg = fdm["inertia/mass-slugs"] * SLUG
        self._lift_per_pascal = fdm["metrics/Sw-sqft"] * FT * FT / (mass_kg * G_PAPER)
        self._steps = 0  # the clock is steps * dt: no drift from summing dt
        self._t = 0.0
        self._sample()
        self._previous_alpha = None
        self._state = self._make_state()

    # ---- setup -------------------------------------------------------------------------
    def _set_initial_condition(self, s: InitialState) -> None:
        """Attitude and ground velocity such that the AIR-relative state is the paper's x0:
        wings level, no sideslip, alpha from the lift curve at CL_target."""
        fdm = self.fdm
        alpha = self.loops.cl_hold.alpha_from_lift_curve(self.loops.config.CL_target)
        wind_east, wind_north = self._mean_wind(0.0, s.z)
        air_north = s.V * math.cos(s.gamma) * math.sin(s.psi)
        air_east = s.V * math.cos(s.gamma) * math.cos(s.psi)
        air_down = -s.V * math.sin(s.gamma)
        # Initial pitch rate = the point-mass gamma-dot at this state, so both plants
        # start on the same path curvature.
        p = GliderParams()
        lift_accel = 0.5 * p.rho * s.V ** 2 * p.wing_area * self.loops.config.CL_target / p.mass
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
        """JSBSim's own MIL-F-8785C model (FGWinds), with this intensity and its own seeded generator."""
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
            "alphadot": "aero/alphadot-air-rad_sec",
        }
        self._n = {}
        for key, name in names.items():
            node = pm.get_node(name)
            if node is None:
                raise RuntimeError(f"JSBSim property {name!r} missing from the albatross model")
            self._n[key] = node
        h, lat, lon, phi, theta, psi, p, q, r, vn, ve, vd, CL, qbar = (self._n[k].get_double_value for k in (
            "h", "lat", "lon", "phi", "theta", "psi", "p", "q", "r", "vn", "ve", "vd", "CL", "qbar"))

        def read() -> tuple[float, ...]:
            """The JSBSim state this plant reports, in the order ``_unpack`` takes it."""
            return (h(), lat(), lon(), phi(), theta(), psi(), p(), q(), r(), vn(), ve(), vd(), CL(), qbar())

        self._read = read
        self._read_turbulence = tuple(self._n[k].get_double_value for k in ("turb_n", "turb_e", "turb_d"))
        self._set_air = tuple(self._n[k].set_double_value for k in ("wind_e", "gust_n", "gust_e", "gust_d"))
        self._set_wind_north = self._n["wind_n"].set_double_value
        self._set_alphadot = self._n["alphadot"].set_double_value
        self._set_aileron = self._n["aileron"].set_double_value
        self._set_elevator = self._n["elevator"].set_double_value
        self._set_rudder = self._n["rudder"].set_double_value
        self._run = self.fdm.run
        self._update_loops = self.loops.update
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
        return self._beta

    def step(self, bank_command: float) -> None:
        """Set the wind at the current height, run the inner loops, advance JSBSim one dt."""
        self._advance(bank_command, None)

    def step_surfaces(self, aileron: float, elevator: float, rudder: float) -> None:
        """One dt with the surfaces commanded from outside (rad, this model's signs), the inner
        loops off: what ArduPlane flies through the JSON physics backend (sitl.bridge.json_loop)."""
        self._advance(0.0, (aileron, elevator, rudder))

    def specific_force_body(self) -> tuple[float, float, float]:
        """What an accelerometer at the CG reads (body axes, m/s^2): the non-gravitational forces
        (aerodynamic and ground; JSBSim adds gravity on its own) over the mass; about
        (0, 0, -9.81) in level flight."""
        fx, fy, fz, m = (f() for f in self._specific)
        k = LBF / (m * SLUG)
        return fx * k, fy * k, fz * k

    def _advance(self, bank_command: float, surfaces: tuple[float, float, float] | None) -> None:
        if self._ditch_time is not None:
            return
        if self.fdm is None:
            raise RuntimeError("JSBSimGlider.step() after close()")
        self._set_wind_north(self._wind_north / FT)  # -W(z) at the current height, from _unpack
        if self._air_changes:
            self._apply_air()
        alpha, previous_alpha = self._alpha, self._previous_alpha
        self._set_alphadot(self._alphadot_jsbsim0 if previous_alpha is None
                           else (alpha - previous_alpha) / self.dt)
        self._previous_alpha = alpha
        if surfaces is None:
            aileron, elevator, rudder = self._update_loops(
                bank_command, self._phi, self._theta, self._p, self._q, self._r, alpha, self._beta, self._V,
                self._CL, self._nz)
        else:
            aileron, elevator, rudder = surfaces
        self._set_aileron(aileron)
        self._set_elevator(elevator)
        self._set_rudder(rudder)
        previous = self._raw
        self._run()
        raw = self._read()
        self._steps += 1
        t = self._steps * self.dt
        if not math.isfinite(sum(raw)):  # any NaN or inf poisons the sum
            self._end(t, "non-finite JSBSim state", previous)
        elif raw[0] <= 0.0:
            self._end(t, "touched the sea (z <= 0)", previous)
        else:
            self._raw = raw
            self._unpack(raw)
            self._t = t
            self._state = None  # built lazily by state()

    def state(self) -> VehicleState:
        if self._state is None:
            self._state = self._make_state()
        return self._state

    def close(self) -> None:
        self.fdm = None
        self._n = {}
        self._read = self._run = None
        self._set_wind_north = self._set_alphadot = self._set_aileron = None
        self._set_elevator = self._set_rudder = None
        self._set_air = self._read_turbulence = self._specific = ()

    # ---- internals ---------------------------------------------------------------------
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

    def _end(self, t: float, reason: str, previous: tuple[float, ...]) -> None:
        """Ditch: freeze at the last state above the sea (never a NaN or negative z)."""
        self._ditch_time = t
        self.ditch_reason = reason
        self._raw = previous
        self._unpack(previous)
        self._state = self._make_state()  # at the last time above the sea
        self._t = t  # the clock stops at the ditch

    def _sample(self) -> None:
        self._raw = self._read()
        self._unpack(self._raw)

    def _unpack(self, raw: tuple[float, ...]) -> None:
        """JSBSim's state (ft, ft/s, rad) to SI, plus the air-relative V, alpha, beta and the wind."""
        h_ft, self._lat, self._lon, phi, theta, psi, self._p, self._q, self._r, vn, ve, vd, CL, qbar_psf = raw
        self._phi, self._theta, self._psi, self._CL = phi, theta, psi, CL
        # L / (m g) from JSBSim's own lift coefficient and dynamic pressure (the paper's g)
        self._nz = CL * qbar_psf * PSF * self._lift_per_pascal
        self._z = z = h_ft * FT
        self._vn, self._ve, self._vd = vn, ve, vd = vn * FT, ve * FT, vd * FT
        if self.air is None:
            self._wind_north = wind_north = -self._W(z) if z > 0 else -self._W(0.0)
            # air-relative velocity, NED, then in body axes for alpha/beta
            an, ae, ad = vn - wind_north, ve, vd
        else:
            an, ae, ad = self._air_relative(z, vn, ve, vd)
        self._V = V = math.sqrt(an * an + ae * ae + ad * ad)
        self._air_ned = (an, ae, ad)
        sph, cph = math.sin(phi), math.cos(phi)
        sth, cth = math.sin(theta), math.cos(theta)
        sps, cps = math.sin(psi), math.cos(psi)
        u = cth * cps * an + cth * sps * ae - sth * ad
        v = (sph * sth * cps - cph * sps) * an + (sph * sth * sps + cph * cps) * ae + sph * cth * ad
        w = (cph * sth * cps + sph * sps) * an + (cph * sth * sps - sph * cps) * ae + cph * cth * ad
        self._alpha = math.atan2(w, u)
        self._beta = math.asin(max(-1.0, min(1.0, v / V))) if V > 0 else 0.0

    def _air_relative(self, z: float, vn: float, ve: float, vd: float) -> tuple[float, float, float]:
        """The total wind at the glider (mean at this height and time, gusts, JSBSim's last
        turbulence sample) and the air-relative velocity (NED, m/s) it leaves."""
        z = z if z > 0.0 else 0.0
        if self._steady_direction is not None:  # a steady wind from any direction: the profile turned
            W = self._W(z)
            east, north = -W * self._steady_direction[0], -W * self._steady_direction[1]
        else:
            east, north = self._mean.vector(self._steps * self.dt, z, xp=SCALAR_OPS)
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

    def _make_state(self) -> VehicleState:
        an, ae, ad = self._air_ned
        x, y = self._position_xy()
        return VehicleState(
            t=self._t, x=x, y=y, z=self._z, V=self._V,
            gamma=math.atan2(-ad, math.hypot(an, ae)), psi=math.atan2(an, ae),
            roll=self._phi, pitch=self._theta, yaw=self._psi % (2 * math.pi),
            p=self._p, q=self._q, r=self._r,
            v_north=self._vn, v_east=self._ve, v_down=self._vd,
            wind_north=self._wind_north if self.air is None else self._wind_total[0],
            wind_east=0.0 if self.air is None else self._wind_total[1],
            alpha=self._alpha, CL=self._CL, load_factor=self._nz,
        )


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
