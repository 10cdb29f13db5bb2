"""Measured performance of the inner loops on the JSBSim glider, and its cross-check with the point mass.

Each function flies a short scenario and returns numbers; tests assert on them and
``python -m sitl.plants.performance`` prints them all (the figures in docs/jsbsim.md; the
paper's initial states on both plants: ``python -m sitl.paper.starts``).
Everything starts from a trimmed wings-level glide at the vehicle's held CL (the albatross:
1.5) high above the sea in calm air unless it says otherwise. Every function takes
``aircraft`` (``sitl.aircraft``; the albatross by default):
``python -m sitl.plants.performance --aircraft ds3m`` prints the second airframe's figures.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jsbsim_models.root import ALBATROSS
from sitl.aircraft import aircraft as aircraft_spec
from sitl.plants.base import InitialState
from sitl.wind import CalmAir, LogisticWind, WindProfile


def trimmed_glide(z: float = 300.0, CL: float | None = None, aircraft: str = ALBATROSS) -> InitialState:
    """Steady wings-level glide of the aircraft's polar at ``CL`` (default: its held CL), heading East."""
    p = aircraft_spec(aircraft).glider_params(CL)
    gamma = -math.atan(1.0 / p.glide_ratio(CL))
    return InitialState(0.0, 0.0, z, p.glide_speed(CL), gamma, 0.0)


@dataclass
class Flight:
    """Time histories of one JSBSim flight (arrays over the physics steps)."""

    t: np.ndarray
    command: np.ndarray
    roll: np.ndarray
    p: np.ndarray
    beta: np.ndarray
    CL: np.ndarray
    V: np.ndarray
    aileron: np.ndarray


def fly_jsbsim(command: Callable[[float], float], duration_s: float, settle_s: float = 1.0,
               initial: InitialState | None = None, wind: WindProfile | None = None,
               aircraft: str = ALBATROSS, **loop_options: object) -> Flight:
    """Fly ``command(t)`` for ``duration_s`` after ``settle_s`` of wings level; t = 0 at the start."""
    from sitl.plants.jsbsim_glider import JSBSimGlider

    glider = JSBSimGlider(wind or CalmAir(), initial or trimmed_glide(aircraft=aircraft), aircraft=aircraft,
                          **loop_options)
    rows = []
    try:
        for _ in range(int(round((settle_s + duration_s) / glider.dt))):
            t = glider.t - settle_s
            c = command(t) if t >= 0 else 0.0
            glider.step(c)
            s = glider.state()
            rows.append((s.t - settle_s, c, s.roll, s.p, glider.sideslip, s.CL, s.V,
                         glider.surface_commands().aileron))
            if glider.ditched:
                raise RuntimeError(f"the glider ditched at t = {glider.ditch_time:.2f} s")
    finally:
        glider.close()
    a = np.array(rows)
    return Flight(*(a[:, i] for i in range(a.shape[1])))


@dataclass(frozen=True)
class StepResponse:
    rise_time_s: float  # 10 % -> 90 %
    overshoot: float  # fraction of the step
    steady_error_deg: float  # mean |error| over the last second
    peak_roll_rate_deg_s: float


def bank_step(step_deg: float = 30.0, duration_s: float = 6.0, aircraft: str = ALBATROSS,
              **loop_options: object) -> StepResponse:
    A = math.radians(step_deg)
    f = fly_jsbsim(lambda t: A, duration_s, aircraft=aircraft, **loop_options)
    after = f.t >= 0
    t, roll = f.t[after], f.roll[after]
    t10 = t[np.argmax(roll >= 0.1 * A)]
    t90 = t[np.argmax(roll >= 0.9 * A)]
    last = t >= t[-1] - 1.0
    return StepResponse(
        rise_time_s=float(t90 - t10),
        overshoot=float((roll.max() - A) / A),
        steady_error_deg=float(math.degrees(np.mean(np.abs(roll[last] - A)))),
        peak_roll_rate_deg_s=float(math.degrees(np.abs(f.p[after]).max())),
    )


@dataclass(frozen=True)
class SineTracking:
    amplitude_ratio: float
    lag_s: float
    peak_roll_rate_deg_s: float
    peak_pb_2V: float
    mean_airspeed: float
    peak_sideslip_deg: float
    aileron_saturated_fraction: float


def bank_sine(amplitude_rad: float, omega_rad_s: float, periods: float = 6.0, aircraft: str = ALBATROSS,
              **loop_options: object) -> SineTracking:
    """Track ``amplitude sin(omega t)``; fit the bank response after two periods."""
    period = 2 * math.pi / omega_rad_s
    f = fly_jsbsim(lambda t: amplitude_rad * math.sin(omega_rad_s * t), periods * period, aircraft=aircraft,
                   **loop_options)
    keep = f.t >= 2 * period
    t, y = f.t[keep], f.roll[keep]
    basis = np.column_stack([np.sin(omega_rad_s * t), np.cos(omega_rad_s * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(basis, y, rcond=None)[0]
    p = np.abs(f.p[keep])
    V = float(f.V[keep].mean())
    limit = max(np.abs(f.aileron).max(), 1e-9)
    return SineTracking(
        amplitude_ratio=float(math.hypot(a, b) / amplitude_rad),
        lag_s=float(-math.atan2(b, a) / omega_rad_s),
        peak_roll_rate_deg_s=float(math.degrees(p.max())),
        peak_pb_2V=float(p.max() * aircraft_spec(aircraft).airframe.span_m / (2 * V)),
        mean_airspeed=V,
        peak_sideslip_deg=float(math.degrees(np.abs(f.beta[keep]).max())),
        aileron_saturated_fraction=float(np.mean(np.abs(f.aileron[keep]) >= 0.999 * limit)),
    )


@dataclass(frozen=True)
class RollAuthority:
    peak_roll_rate_deg_s: float
    peak_pb_2V: float
    airspeed: float


def roll_authority(aircraft: str = ALBATROSS, **loop_options: object) -> RollAuthority:
    """Full-aileron roll: a bank step to the 80 deg limit saturates the ailerons; peak p."""
    f = fly_jsbsim(lambda t: math.radians(80.0), 1.5, aircraft=aircraft, **loop_options)
    after = f.t >= 0
    i = int(np.argmax(np.abs(f.p[after])))
    p, V = abs(f.p[after][i]), f.V[after][i]
    span = aircraft_spec(aircraft).airframe.span_m
    return RollAuthority(float(math.degrees(p)), float(p * span / (2 * V)), float(V))


@dataclass(frozen=True)
class CLHold:
    max_error: float  # max |CL - target| once settled
    mean_CL: float
    bank_deg_range: tuple[float, float]


def cl_hold_in_bank(bank_deg: float = 45.0, settle_s: float = 8.0, hold_s: float = 10.0,
                    CL_target: float | None = None, aircraft: str = ALBATROSS, **loop_options: object) -> CLHold:
    """Steady banked glide: CL error after ``settle_s`` in the bank, over ``hold_s`` (``CL_target``
    default: the vehicle's held CL)."""
    CL_target = aircraft_spec(aircraft).CL if CL_target is None else CL_target
    f = fly_jsbsim(lambda t: math.radians(bank_deg), settle_s + hold_s,
                   initial=trimmed_glide(CL=CL_target, aircraft=aircraft), aircraft=aircraft,
                   CL_target=CL_target, **loop_options)
    keep = f.t >= settle_s
    CL = f.CL[keep]
    return CLHold(float(np.abs(CL - CL_target).max()), float(CL.mean()),
                  (float(math.degrees(f.roll[keep].min())), float(math.degrees(f.roll[keep].max()))))


def cross_validation_schedule(t: float) -> float:
    """Bank schedule for the cross-check: a slow S-turn with an ESC-like 5 rad/s dither."""
    return 0.6 * math.sin(0.6 * t) + 0.1 * math.sin(5.0 * t)


@dataclass(frozen=True)
class CrossValidation:
    max_energy_error: float  # max |e_jsb - e_pm| / e_pm
    max_altitude_error_m: float
    z_range_m: tuple[float, float]  # of the JSBSim flight
    V_range: tuple[float, float]
    duration_s: float


def cross_validate(initial: InitialState = InitialState(0.0, 0.0, 20.0, 16.0, 0.0, 0.0),
                   duration_s: float = 10.0, wind: WindProfile | None = None,
                   schedule: Callable[[float], float] = cross_validation_schedule,
                   bank_time_constant: float = 0.1, aircraft: str = ALBATROSS,
                   **loop_options: object) -> CrossValidation:
    """The same bank schedule flown by JSBSim and the point mass of the same aircraft from the same state."""
    from companion.objective import total_energy
    from sitl.plants.jsbsim_glider import JSBSimGlider
    from sitl.plants.point_mass_vehicle import PointMassVehicle

    wind = wind or LogisticWind()
    jsb = JSBSimGlider(wind, initial, aircraft=aircraft, **loop_options)
    pm = PointMassVehicle(wind, initial, jsb.params, dt=jsb.dt, bank_time_constant=bank_time_constant)
    de, dz, zs, Vs = [], [], [], []
    try:
        for _ in range(int(round(duration_s / jsb.dt))):
            c = schedule(jsb.t)
            jsb.step(c)
            pm.step(c)
            if jsb.ditched or pm.ditched:
                raise RuntimeError(f"ditched during the cross-check: JSBSim {jsb.ditch_time}, "
                                   f"point mass {pm.ditch_time}")
            a, b = jsb.state(), pm.state()
            ea, eb = total_energy(a.V, a.z), total_energy(b.V, b.z)
            de.append(abs(ea - eb) / eb)
            dz.append(abs(a.z - b.z))
            zs.append(a.z)
            Vs.append(a.V)
    finally:
        jsb.close()
    return CrossValidation(max(de), max(dz), (min(zs), max(zs)), (min(Vs), max(Vs)), duration_s)


#: The start height of the shear-crossing cross-checks: the lighter ds3m, holding CL 0.95, flies the
#: albatross's 8 m start into the sea upwind on both plants (0.16 m apart at the touch), so it starts 0.5 m higher.
SHEAR_START_Z = {ALBATROSS: 8.0, "ds3m": 8.5}


def report(aircraft: str = ALBATROSS, **loop_options: object) -> list[str]:
    lines = [f"aircraft {aircraft}"]
    loop_options = dict(loop_options, aircraft=aircraft)
    CL = aircraft_spec(aircraft).CL
    s = bank_step(**loop_options)
    lines.append(f"bank step 0->30 deg: rise 10-90 % {s.rise_time_s:.3f} s, overshoot "
                 f"{100 * s.overshoot:.1f} %, steady error {s.steady_error_deg:.2f} deg, "
                 f"peak p {s.peak_roll_rate_deg_s:.0f} deg/s")
    for amplitude, omega in ((0.2, 5.0), (0.7, 2.4)):
        m = bank_sine(amplitude, omega, **loop_options)
        lines.append(
            f"bank sine +-{amplitude} rad at {omega} rad/s: amplitude ratio {m.amplitude_ratio:.2f}, "
            f"lag {m.lag_s:.3f} s, peak p {m.peak_roll_rate_deg_s:.0f} deg/s (pb/2V {m.peak_pb_2V:.3f} "
            f"at {m.mean_airspeed:.1f} m/s), needed {math.degrees(amplitude * omega):.0f} deg/s, "
            f"peak sideslip {m.peak_sideslip_deg:.0f} deg, ailerons on the stops "
            f"{100 * m.aileron_saturated_fraction:.0f} % of the time")
    r = roll_authority(**loop_options)
    lines.append(f"full-aileron roll: peak p {r.peak_roll_rate_deg_s:.0f} deg/s, pb/2V "
                 f"{r.peak_pb_2V:.3f} at {r.airspeed:.1f} m/s")
    c = cl_hold_in_bank(**loop_options)
    lines.append(f"CL hold in a 45 deg banked glide: max |CL - {CL:g}| {c.max_error:.3f}, mean CL "
                 f"{c.mean_CL:.3f}, bank {c.bank_deg_range[0]:.1f}..{c.bank_deg_range[1]:.1f} deg")
    x = cross_validate(**loop_options)
    lines.append(f"cross-validation vs point mass (10 s, logistic wind, z0 20 m, V0 16 m/s): "
                 f"max energy error {100 * x.max_energy_error:.2f} %, max altitude error "
                 f"{x.max_altitude_error_m:.2f} m (JSBSim z {x.z_range_m[0]:.1f}..{x.z_range_m[1]:.1f} m, "
                 f"V {x.V_range[0]:.1f}..{x.V_range[1]:.1f} m/s)")
    z0 = SHEAR_START_Z[aircraft]
    for heading, name in ((math.pi / 2, "upwind"), (-math.pi / 2, "downwind")):
        x = cross_validate(InitialState(0.0, 0.0, z0, 14.0, -0.05, heading),
                           schedule=lambda t: 0.4 * math.sin(0.4 * t), **loop_options)
        lines.append(f"cross-validation into the shear (z0 {z0:g} m, V0 14 m/s, {name}, bank 0.4 sin 0.4t): "
                     f"max energy error {100 * x.max_energy_error:.2f} %, max altitude error "
                     f"{x.max_altitude_error_m:.2f} m (JSBSim z {x.z_range_m[0]:.1f}..{x.z_range_m[1]:.1f} m)")
    return lines


if __name__ == "__main__":
    import sys

    args = sys.argv[1:]
    name = ALBATROSS
    if args[:1] == ["--aircraft"] and len(args) >= 2:
        name, args = args[1], args[2:]
    options = {k: float(v) for k, v in (a.split("=", 1) for a in args)}
    for line in report(name, **options):
        print(line)
