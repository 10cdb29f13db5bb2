"""The planner of the model-based soaring controller: a family of periodic soaring loops for an airframe in a wind profile.

Each loop is a solution of the airframe's point-mass equations (``companion.flight_model``,
with the vehicle's CL schedule) that turns once (heading psi(T) = psi(0) + 2 pi, the
heading measured against the mean wind, pi/2 into it) and closes on itself in height,
airspeed, path angle and bank, found by Radau collocation (``companion.collocation``) and
IPOPT. Its objective is the most robust loop: the largest drag multiplier k at which it is
still periodic, so flown on the real airframe (k = 1) it carries a drag reserve of
(k - 1) D against the gusts (this structure was measured outside the project first:
``../shared/research/planner-notes.md``). Bounds: the bottom at least ``z_floor_m`` above
the sea, the load factor at most the airframe's, the bank between ``bank_min`` (so the
heading, the loop's phase, always advances) and the airframe's limit, the roll rate within
its limit.

The family adds loops of less energy: the same objective with the loop's mean specific
energy e = z + V^2/2g held ``levels`` metres below the most robust loop's. The tracker
(``companion.cycle_tracker``) flies the member whose energy the glider has, so a glider that
lost energy to a gust flies a smaller loop instead of stalling at the top of the big one;
above the most robust loop it flies that loop raised by the surplus.

The profile is one of the companion's fitted forms (``companion.wind_profile``: logistic,
logarithmic, or the shape-free monotone sum of steps), and its numbers and the drag factor are
the NLP's parameters: one pair of solvers per form is built once (seconds) and each family is
re-solved from them (0.3-1 s). Pure computation: no I/O, no clock; ``companion.plan_worker`` runs it beside the
50 Hz loop.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from companion.airframe import Airframe
from companion.schema import param

TWO_PI = 2.0 * math.pi

#: Terms of the planner's shape-free (monotone) form: a fitted monotone profile with fewer uses 0 weights.
MONOTONE_TERMS = 41

#: The planner's profile forms (``companion.wind_profile``'s fitted forms) and their number of values.
FORMS = {"logistic": 4, "log": 2, "monotone": 2 * MONOTONE_TERMS + 2}


def planner_values(profile: Any) -> tuple[str, list[float]]:
    """(form, values) of a fitted profile (``companion.wind_profile``) as the planner takes it."""
    from companion.wind_profile import LogisticProfile, LogProfile, MonotoneProfile

    if isinstance(profile, LogisticProfile):
        return "logistic", [profile.W0, profile.zm, profile.delta, profile.base]
    if isinstance(profile, LogProfile):
        return "log", [profile.V_ref, profile.z0]
    if isinstance(profile, MonotoneProfile):
        weights, centres = _at_most(MONOTONE_TERMS, profile.weights, profile.centres)
        pad = MONOTONE_TERMS - len(weights)
        centres = centres + [centres[-1] if centres else 0.0] * pad
        return "monotone", [profile.base, profile.width] + weights + [0.0] * pad + centres
    raise ValueError(f"cycle planner: no planner form for a {type(profile).__name__}")


def _at_most(n: int, weights: Sequence[float], centres: Sequence[float]) -> tuple[list[float], list[float]]:
    """A monotone profile's steps cut to ``n`` terms (a fit over a tall height range has more bins
    than the planner's form): the empty steps dropped, then the lightest adjacent pair merged into
    one step of their summed weight at their weighted centre, until ``n`` are left."""
    steps = [(float(w), float(c)) for w, c in zip(weights, centres) if w > 0.0]
    while len(steps) > n:
        i = min(range(len(steps) - 1), key=lambda j: steps[j][0] + steps[j + 1][0])
        (w1, c1), (w2, c2) = steps[i], steps[i + 1]
        steps[i:i + 2] = [(w1 + w2, (w1 * c1 + w2 * c2) / (w1 + w2))]
    return [w for w, _ in steps], [c for _, c in steps]


def symbolic_profile(form: str, values: Sequence[Any], log_z_ref: float = 10.0) -> Any:
    """The profile of a planner form from its values (numbers or CasADi symbols)."""
    from companion.wind_profile import LogisticProfile, LogProfile, MonotoneProfile

    if form == "logistic":
        return LogisticProfile(*values)
    if form == "log":
        return LogProfile(values[0], values[1], z_ref=log_z_ref)
    if form == "monotone":
        n = MONOTONE_TERMS
        return MonotoneProfile(values[0], tuple(values[2:2 + n]), tuple(values[2 + n:2 + 2 * n]), values[1])
    raise ValueError(f"cycle planner: unknown profile form {form!r}; known: {', '.join(FORMS)}")


@dataclass(frozen=True, kw_only=True)
class PlanParams:
    """The config section ``cycle.plan``."""

    z_floor_m: float = param(2.5, minimum=0.3, doc="the planned loop's least height above the sea, m")
    bank_min_deg: float = param(8.6, minimum=0.0, maximum=45.0,
                                doc="the planned loop's least bank, deg: its heading (the phase) always advances")
    V_min_mps: float = param(6.0, minimum=1.0, doc="the planned loop's least airspeed, m/s")
    levels_m: tuple[float, ...] = param((-8.0, -6.0, -4.0, -2.0), kind=list,
                                        doc="the family's smaller loops: mean energy this many m below the most "
                                            "robust loop's")
    intervals: int = param(30, minimum=10, maximum=400, doc="collocation intervals per loop (30: the loop of 60 to 0.1 %)")
    grid: int = param(360, minimum=36, doc="points per loop of the tracker's tables")


@dataclass
class CycleFamily:
    """Loops of increasing mean energy, tabulated over the loop phase theta (heading against the wind).

    ``tables[name]`` has one row per member and ``grid`` + 1 columns over theta in [0, 2 pi]
    (the last the first again): height ``z`` (m), airspeed ``V`` (m/s), path angle ``gamma``
    and bank ``phi`` (rad), the phase rate ``psidot`` (rad/s) and energy ``e`` (m). ``levels``
    are the members' mean energies (m), ``k`` their drag multipliers, ``period`` their
    periods (s); ``nominal`` is the most robust member, whose within-loop energy variation
    ``eps`` maps a measured energy to a level at any phase.
    """

    levels: np.ndarray
    k: np.ndarray
    period: np.ndarray
    tables: dict[str, np.ndarray]
    nominal: int
    solve_s: float = 0.0
    failed: int = 0  # members whose solve did not converge (left out)
    grid: np.ndarray = field(init=False)
    eps: np.ndarray = field(init=False)

    NAMES = ("z", "V", "gamma", "phi", "psidot", "e")

    def __post_init__(self) -> None:
        self.grid = np.linspace(0.0, TWO_PI, self.tables["z"].shape[1])
        self.eps = self.tables["e"][self.nominal] - self.levels[self.nominal]

    @property
    def top(self) -> float:
        return float(self.levels[-1])

    @property
    def k_nominal(self) -> float:
        return float(self.k[self.nominal])

    def _column(self, theta: float) -> tuple[int, float]:
        x = (theta % TWO_PI) / TWO_PI * (len(self.grid) - 1)
        i = min(int(x), len(self.grid) - 2)
        return i, x - i

    def level_of(self, theta: float, e: float) -> float:
        """The family level (a mean energy, m) of a glider with specific energy ``e`` at phase ``theta``."""
        i, w = self._column(theta)
        return e - (self.eps[i] * (1.0 - w) + self.eps[i + 1] * w)

    def at(self, theta: float, level: float, surplus_share: float = 1.0) -> dict[str, float]:
        """The reference at phase ``theta`` (rad) and ``level`` (m): between members, or above the top
        one that member raised by ``surplus_share`` of the surplus."""
        i, w = self._column(theta)
        L = self.levels
        if len(L) == 1 or level <= L[0]:
            j, f = 0, 0.0
        elif level >= L[-1]:
            j, f = len(L) - 2, 1.0
        else:
            j = min(max(int(np.searchsorted(L, level)) - 1, 0), len(L) - 2)
            f = (level - L[j]) / (L[j + 1] - L[j])
        out = {}
        for name in self.NAMES:
            a = self.tables[name]
            lower = a[j, i] * (1.0 - w) + a[j, i + 1] * w
            if len(L) == 1:
                out[name] = float(lower)
                continue
            upper = a[j + 1, i] * (1.0 - w) + a[j + 1, i + 1] * w
            out[name] = float(lower * (1.0 - f) + upper * f)
        if level > L[-1]:
            out["z"] += surplus_share * (level - L[-1])
            out["e"] += surplus_share * (level - L[-1])
        return out

    def summary(self) -> dict[str, Any]:
        """What a record of this plan says: the nominal loop's shape and the family's range."""
        n = self.nominal
        return {"k": self.k_nominal, "period_s": float(self.period[n]), "members": len(self.levels),
                "e_mean_m": float(self.levels[n]), "z_min_m": float(self.tables["z"][n].min()),
                "z_max_m": float(self.tables["z"][n].max()), "V_min_mps": float(self.tables["V"][n].min()),
                "V_max_mps": float(self.tables["V"][n].max()), "solve_s": self.solve_s, "failed": self.failed}


class CyclePlanner:
    """The two NLPs of one profile form for one airframe, built once, re-solved per family."""

    def __init__(self, airframe: Airframe, form: str, params: PlanParams = PlanParams()) -> None:
        import casadi as ca  # the planner's solver; imported where it is used

        if form not in FORMS:
            raise ValueError(f"cycle planner: unknown profile form {form!r}; known: {', '.join(FORMS)}")
        self.ca = ca
        self.airframe = airframe
        self.params = params
        self.form = form
        self.n_profile = FORMS[form]
        # NLP parameters: the profile's values, then the drag factor, then the energy level
        self.robust = self._nlp(energy_level=False)
        self.level = self._nlp(energy_level=True)
        self._previous: Any = None  # the last most robust loop solved: the next solve's second start

    def forget(self) -> None:
        """Drop the last loop (a new flight starts from the guess alone, whatever flew before)."""
        self._previous = None

    # -- transcription ---------------------------------------------------------------------
    def _nlp(self, energy_level: bool) -> Any:
        from companion.collocation import Collocation
        from companion.flight_model import derivatives

        ca, af, p = self.ca, self.airframe, self.params
        n_fixed = self.n_profile + 1 + (1 if energy_level else 0)

        def dynamics(s: Any, u: Any, free: Any, fixed: Any) -> Any:
            wind = symbolic_profile(self.form, [fixed[i] for i in range(self.n_profile)])
            glider = af.glider_params(drag_factor=free[1] * fixed[self.n_profile])
            CL = af.CL_target(s[1], xp=ca, smooth=True)
            d = derivatives([0.0, 0.0, s[0], s[1], s[2], s[3]], s[4], wind, glider, CL=CL, xp=ca)
            return ca.vertcat(d[2], d[3], d[4], d[5], u[0])

        N = p.intervals
        nlp = Collocation(dynamics, 5, 1, 2, [10.0, 15.0, 1.0, 3.0, 1.0], [1.0], [10.0, 1.0],
                          n_intervals=N, degree=3, n_fixed=n_fixed)
        bank_min = math.radians(p.bank_min_deg)
        nlp.bound_states([p.z_floor_m, p.V_min_mps, -1.4, -1e3, bank_min], [200.0, 60.0, 1.4, 1e3, af.bank_max])
        nlp.bound_controls([-af.roll_rate_max], [af.roll_rate_max])
        nlp.bound_params([1.0, 0.05], [60.0, 20.0])
        for _, s, _ in nlp.node_points():
            nlp.constrain(af.load_factor(s[1], xp=ca, smooth=True), -ca.inf, af.load_factor_max)
        s0, sT = nlp.boundary(0), nlp.boundary(N)
        nlp.constrain(ca.vertcat(sT[0] - s0[0], sT[1] - s0[1], sT[2] - s0[2], sT[4] - s0[4]), 0.0, 0.0)
        nlp.constrain(sT[3] - s0[3] - TWO_PI, 0.0, 0.0)
        nlp.fix_boundary_state(0, 3, 0.0)
        if energy_level:
            g = af.gravity
            mean_e = nlp.integral(lambda s, u, free: s[0] + s[1] ** 2 / (2.0 * g)) / nlp.T
            nlp.constrain(mean_e - nlp.fixed[n_fixed - 1], 0.0, 0.0)
        effort = sum(nlp.control(i)[0] ** 2 for i in range(N)) / N
        nlp.build_solver(-nlp.params[1] + 1e-3 * effort, {"ipopt.max_iter": 500})
        return nlp

    # -- solving ---------------------------------------------------------------------------
    def _guess(self, z_low: float, z_high: float) -> None:
        """An elliptic loop between two heights at constant energy, turning at a constant rate."""
        g, T = self.airframe.gravity, 7.0
        e = z_high + max(9.0, self.params.V_min_mps + 2.0) ** 2 / (2.0 * g)

        def states(tau: np.ndarray) -> np.ndarray:
            w = TWO_PI / T
            t = tau * T
            z = 0.5 * (z_low + z_high) - 0.5 * (z_high - z_low) * np.cos(w * t)
            zdot = 0.5 * (z_high - z_low) * w * np.sin(w * t)
            V = np.sqrt(np.maximum(2.0 * g * (e - z), 50.0))
            gamma = np.arcsin(np.clip(zdot / V, -0.9, 0.9))
            return np.array([z, V, gamma, w * t, np.full_like(t, 0.9)])

        self.robust.set_guess(states, lambda tau: np.zeros((1, len(tau))), [T, 1.5])

    def solve(self, values: Sequence[float], drag_factor: float = 1.0,
              guess_heights: tuple[float, float] | None = None) -> CycleFamily | None:
        """The family for a profile (its ``planner_values``) and a drag factor; None if no loop exists."""
        if len(values) != self.n_profile:
            raise ValueError(f"cycle planner: {self.n_profile} {self.form} values expected, got {len(values)}")
        start = time.perf_counter()
        fixed = [float(v) for v in values] + [float(drag_factor)]
        # Two starts, the better loop kept: the elliptic guess, and the last family's loop (the
        # profile moved a little). Either alone can land in a poorer local optimum: warm-started
        # from its own last loop a flight's planner once found k 1.48 where the guess gives 2.39
        # for the same profile (a point-mass flight over MAVLink, which then ditched).
        z_low, z_high = guess_heights or (self.params.z_floor_m + 0.5, self.params.z_floor_m + 10.0)
        self._guess(z_low, z_high)
        candidates = [self.robust.solve(fixed=fixed)]
        if self._previous is not None:
            self.robust.guess_from(self._previous)
            candidates.append(self.robust.solve(fixed=fixed))
        converged = [c for c in candidates if c.converged]
        if not converged:
            return None
        base = max(converged, key=lambda c: float(c.params[1]))
        self._previous = base
        members = [base]
        g = self.airframe.gravity
        e0 = _mean_energy(base, g)
        failed = 0
        for offset in self.params.levels_m:
            self.level.guess_from(base)
            m = self.level.solve(fixed=fixed + [e0 + offset])
            if m.converged:
                members.append(m)
            else:
                failed += 1
        members.sort(key=lambda r: _mean_energy(r, g))
        family = _tabulate(members, members.index(base), self.params.grid, g)
        family.solve_s = time.perf_counter() - start
        family.failed = failed
        return family


def _mean_energy(result: Any, g: float) -> float:
    z, V = result.states[0], result.states[1]
    t = result.tau * result.params[0]
    return float(np.trapezoid(z + V ** 2 / (2.0 * g), t) / result.params[0])


def _tabulate(members: list[Any], nominal: int, grid: int, g: float) -> CycleFamily:
    theta = np.linspace(0.0, TWO_PI, grid + 1)
    tables: dict[str, list[np.ndarray]] = {name: [] for name in CycleFamily.NAMES}
    for r in members:
        z, V, gamma, psi, phi = r.states
        t = r.tau * r.params[0]
        phase = psi - psi[0]
        row = {"z": z, "V": V, "gamma": gamma, "phi": phi, "psidot": np.gradient(psi, t)}
        for name, values in row.items():
            tables[name].append(np.interp(theta, phase, values))
        tables["e"].append(tables["z"][-1] + tables["V"][-1] ** 2 / (2.0 * g))
    return CycleFamily(levels=np.array([_mean_energy(r, g) for r in members]),
                       k=np.array([float(r.params[1]) for r in members]),
                       period=np.array([float(r.params[0]) for r in members]),
                       tables={name: np.array(rows) for name, rows in tables.items()}, nominal=nominal)
