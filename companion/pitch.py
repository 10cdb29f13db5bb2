"""The opt-in pitch setpoint: hold a lift coefficient on an autopilot that has no CL hold (issue 11).

With the roll-only contract (the default, ``companion.link.ROLL_ONLY_TYPE_MASK``) the vehicle
flies pitch itself: our bridge holds the paper's CL 1.5, real ArduPlane flies TECS (in its
gliding mode: pitch for AIRSPEED_CRUISE). With ``setpoint.pitch.enabled`` the companion
also commands pitch, in the same SET_ATTITUDE_TARGET (``ROLL_PITCH_TYPE_MASK``):

    pitch = the pitch at which the air-relative path angle gamma (measured: climb rate over
            airspeed), the bank flown and no sideslip give the angle of attack
            alpha_t = alpha_zero_lift + CL_t / CL_alpha (the model's lift curve)

with CL_t the hold's CL, or the vehicle's CL schedule at the measured airspeed (CL held up
to ``above_mps``, unloaded above it; ``sitl.autopilot.cl_schedule``). Open loop in CL: the
companion measures no CL, so an error of the lift curve or of the autopilot's pitch
tracking is a CL error (measured on ArduPlane: docs/arduplane.md).

The geometry (no sideslip): sin(gamma) = cos(alpha) sin(theta) - cos(phi) sin(alpha) cos(theta),
so theta = atan2(b, a) + asin(sin(gamma) / hypot(a, b)), a = cos(alpha), b = cos(phi) sin(alpha);
wings level that is theta = gamma + alpha.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from companion.schema import Field

PITCH_SCHEMA = {
    "enabled": Field(bool, default=False,
                     doc="also command pitch (roll and pitch bits of SET_ATTITUDE_TARGET) to hold CL; off: roll "
                         "only, the vehicle flies pitch"),
    "CL": Field(float, default=1.5, minimum=0.05, maximum=3.0, doc="the lift coefficient held"),
    "CL_alpha": Field(float, default=5.5, minimum=0.1, maximum=20.0,
                      doc="the airframe's lift-curve slope (1/rad; the JSBSim albatross: 5.5)"),
    "alpha_zero_lift_deg": Field(float, default=-4.687, minimum=-20.0, maximum=20.0,
                                 doc="the angle of attack of zero lift (deg; the albatross: -4.687)"),
    "min_deg": Field(float, default=-40.0, minimum=-90.0, maximum=0.0, doc="lowest pitch commanded"),
    "max_deg": Field(float, default=40.0, minimum=0.0, maximum=90.0,
                     doc="highest pitch commanded (the autopilot clips at its own limit too)"),
    "lead_s": Field(float, default=0.0, minimum=0.0, maximum=2.0,
                    doc="phase lead on the pitch setpoint against the autopilot's pitch lag: setpoint + lead_s x "
                        "its rate (low-passed over lead_tau_s); 0: off"),
    "lead_tau_s": Field(float, default=0.1, minimum=0.001, maximum=2.0, doc="low-pass of the setpoint's rate (s)"),
    "feedback": {
        "enabled": Field(bool, default=False,
                         doc="close the loop on the lift: correct the angle of attack the pitch setpoint is made "
                             "for by the CL the accelerometer measures (SCALED_IMU, streamed when on) against "
                             "the CL target"),
        "mass_kg": Field(float, default=8.5, minimum=0.01, doc="the airframe's mass (the albatross: 8.5 kg)"),
        "wing_area_m2": Field(float, default=0.65, minimum=0.001, doc="its wing area (the albatross: 0.65 m^2)"),
        "air_density": Field(float, default=1.225, minimum=0.1, maximum=2.0, doc="kg/m^3"),
        "ki_deg_s": Field(float, default=12.0, minimum=0.0, maximum=200.0,
                          doc="integral gain: degrees of angle of attack per second per unit of CL error"),
        "kp_deg": Field(float, default=4.0, minimum=0.0, maximum=50.0,
                        doc="proportional gain: degrees of angle of attack per unit of CL error (filtered)"),
        "tau_s": Field(float, default=0.1, minimum=0.0, maximum=5.0, doc="low-pass of the measured CL (s)"),
        "max_deg": Field(float, default=15.0, minimum=0.0, maximum=30.0,
                         doc="the largest correction of the angle of attack (deg)"),
        "min_airspeed_ms": Field(float, default=8.0, minimum=0.1,
                                 doc="below this airspeed the measured CL is not used (the correction holds)"),
    },
    "schedule": {
        "enabled": Field(bool, default=False,
                         doc="unload the wing above above_mps: CL = CL - slope (V - above_mps), at least CL_min "
                             "(the soaring vehicle's schedule, sitl/autopilot/cl_schedule.py)"),
        "slope": Field(float, default=0.1473, minimum=0.0, doc="CL per m/s above above_mps"),
        "above_mps": Field(float, default=18.7475, minimum=0.0, doc="m/s"),
        "CL_min": Field(float, default=0.4268, minimum=0.01, doc="the least CL the schedule asks"),
    },
}

SETPOINT_SCHEMA = {"pitch": PITCH_SCHEMA}


def schedule_from_config(cfg: dict[str, Any]) -> tuple[float, float, float] | None:
    """(slope, above_mps, CL_min) of a ``schedule`` section, None when it is off."""
    return (cfg["slope"], cfg["above_mps"], cfg["CL_min"]) if cfg["enabled"] else None


def scheduled_CL(CL: float, schedule: tuple[float, float, float] | None, V: float) -> float:
    """The vehicle's CL target at airspeed V: ``CL`` held, unloaded above ``above_mps`` by the schedule."""
    if schedule is None:
        return CL
    slope, above, CL_min = schedule
    return max(min(CL_min, CL), min(CL, CL - slope * (V - above)))


def pitch_for_alpha(gamma: float, alpha: float, phi: float) -> float:
    """The pitch (rad) that gives angle of attack ``alpha`` on path angle ``gamma`` at bank ``phi`` (no sideslip)."""
    a = math.cos(alpha)
    b = math.cos(phi) * math.sin(alpha)
    r = math.hypot(a, b)
    return math.atan2(b, a) + math.asin(max(-1.0, min(1.0, math.sin(gamma) / r)))


class Lead:
    """x + lead_s dx/dt, the rate low-passed (first order, tau_s) and updated only when t advances."""

    def __init__(self, lead_s: float, tau_s: float) -> None:
        self.lead_s, self.tau_s = lead_s, tau_s
        self.reset()

    def reset(self) -> None:
        self._last: tuple[float, float] | None = None
        self.rate = 0.0

    def __call__(self, t: float, x: float) -> float:
        if self._last is not None and t > self._last[0]:
            dt = t - self._last[0]
            self.rate += dt / (self.tau_s + dt) * ((x - self._last[1]) / dt - self.rate)
        if self._last is None or t > self._last[0]:
            self._last = (t, x)
        return x + self.lead_s * self.rate


@dataclass(frozen=True)
class PitchSetpoint:
    CL: float
    CL_alpha: float
    alpha_zero_lift: float  # rad
    min_rad: float
    max_rad: float
    schedule: tuple[float, float, float] | None  # slope, above_mps, CL_min

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> "PitchSetpoint | None":
        """None when the option is off (the roll-only contract)."""
        if not cfg["enabled"]:
            return None
        return cls(cfg["CL"], cfg["CL_alpha"], math.radians(cfg["alpha_zero_lift_deg"]), math.radians(cfg["min_deg"]),
                   math.radians(cfg["max_deg"]), schedule_from_config(cfg["schedule"]))

    def CL_target(self, V: float) -> float:
        return scheduled_CL(self.CL, self.schedule, V)

    def alpha_target(self, V: float, CL: float | None = None) -> float:
        return self.alpha_zero_lift + (self.CL_target(V) if CL is None else CL) / self.CL_alpha

    def pitch(self, V: float, gamma: float, phi: float, CL: float | None = None) -> float:
        """The pitch setpoint (rad, nose up positive) for the measured airspeed, path angle and bank;
        ``CL`` (a controller's ``Command.CL``) instead of the configured CL or its schedule."""
        theta = pitch_for_alpha(gamma, self.alpha_target(V, CL), phi)
        return max(self.min_rad, min(self.max_rad, theta))


def measured_CL(accel_x: float, accel_z: float, alpha: float, V: float, mass_kg: float, wing_area_m2: float,
                air_density: float) -> float:
    """The lift coefficient the accelerometer says: the specific force normal to the airflow in the
    symmetry plane, L/m = a_x sin(alpha) - a_z cos(alpha) (body x forward, z down), over q S / m."""
    lift_per_mass = accel_x * math.sin(alpha) - accel_z * math.cos(alpha)
    return 2.0 * mass_kg * lift_per_mass / (air_density * wing_area_m2 * V * V)


class LiftFeedback:
    """The correction of the angle of attack that makes the flown CL follow its target
    (``setpoint.pitch.feedback``): the pitch setpoint is then the one for alpha_t + correction.

    correction = kp e_f + integral ki e dt, e = CL_target - CL_measured (CL_measured low-passed over
    tau_s), at most +-max_deg; the integral holds while the pitch setpoint is clipped, below
    min_airspeed, without a fresh accelerometer or while ``active`` is false (the vehicle not in
    the companion's hands), so it never winds up against something it does not move.

    The correction is of the angle of attack, not of the pitch: how much alpha a degree of pitch
    gives depends on the bank (d theta / d alpha is about cos(phi) in the geometry; at steep bank
    the autopilot reaches a pitch largely by yawing), so one integral on the pitch cannot be right
    around a loop; the geometry (``pitch_for_alpha``) turns the corrected alpha into the pitch at
    the bank flown (docs/arduplane.md, "The lift in closed loop").
    Why the accelerometer: the specific force normal to the airflow is the lift over the mass,
    measured directly at the IMU's rate; ATTITUDE plus VFR_HUD give the lift only through the
    derivative of the path angle and the airspeed, noisy, and wrong in a shear (the air
    accelerates the glider's airspeed where the ground-referenced climb rate does not see it).
    """

    def __init__(self, cfg: dict[str, Any]) -> None:
        self.cfg = cfg
        self.ki = math.radians(cfg["ki_deg_s"])
        self.kp = math.radians(cfg["kp_deg"])
        self.max_rad = math.radians(cfg["max_deg"])
        self.reset()

    def reset(self) -> None:
        """A gap in the telemetry: the filter restarts; the integral (what the bias is) stays."""
        self._t: float | None = None
        self.CL_filtered = math.nan
        self.error = math.nan
        if not hasattr(self, "integral"):
            self.integral = 0.0

    @property
    def correction(self) -> float:
        e = self.error if math.isfinite(self.error) else 0.0
        return max(-self.max_rad, min(self.max_rad, self.integral + self.kp * e))

    def update(self, t: float, V: float, accel_x: float, accel_z: float, alpha: float, CL_target: float,
               active: bool = True, clipped: int = 0) -> float:
        """Step with one sample (``clipped``: +1 / -1 when the last pitch setpoint sat at its upper /
        lower limit); the correction (rad) to add to the angle of attack target."""
        cfg = self.cfg
        dt = 0.0 if self._t is None or t <= self._t else t - self._t
        self._t = t
        if not (math.isfinite(accel_x) and math.isfinite(accel_z)) or not V >= cfg["min_airspeed_ms"]:
            return self.correction
        CL = measured_CL(accel_x, accel_z, alpha, V, cfg["mass_kg"], cfg["wing_area_m2"], cfg["air_density"])
        if not math.isfinite(self.CL_filtered):
            self.CL_filtered = CL
        else:
            self.CL_filtered += dt / (cfg["tau_s"] + dt) * (CL - self.CL_filtered) if cfg["tau_s"] > 0 else \
                CL - self.CL_filtered
        self.error = CL_target - self.CL_filtered
        step = self.ki * self.error * dt
        if active and not (clipped > 0 and step > 0 or clipped < 0 and step < 0):
            self.integral = max(-self.max_rad, min(self.max_rad, self.integral + step))
        return self.correction
