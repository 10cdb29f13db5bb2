"""A loop flown one way, taken apart one turn at a time: each turn's bottom height and energy change.

The loiter law (``companion.loiter_law``) turns the same way all the time, so its flight
splits naturally into turns: a turn ends each time the unwrapped heading has gone a full
2 pi further from where the flight started. ``turns`` summarises each (its lowest height
and the specific energy e = z + V^2/2g at its start and end); ``energy_map`` pools many
turns by their bottom height. That map is what the loop's energy balance rests on: a turn
that bottoms in the shear layer gains energy, one that stays above it loses energy to drag.
(The altitude-minimum cycles of ``companion.cycles`` cannot show this: their lowest point
is always one of the two minima they run between.)
``window_slopes`` is the other half of the balance: the energy slope a run report judges
(``sitl.run.report.energy_slope``, over the last 200 s), taken over every 200 s window of a
long flight, so its spread shows how often a loop that is energy-neutral on average fails
that criterion by chance. ``energy_regulation`` says where that spread comes from: how
strongly a turn undoes the energy its predecessors left it with, and how much energy each
turn adds that no regulation of the level could have foreseen (its innovation);
``slope_floor`` is the window slope's spread that innovation alone leaves, for a loop that
restored its energy level (a turn's mean energy) completely every turn, and
``share_at_or_above`` the share of windows such a spread leaves at the criterion. Given
the flight's wind budget (``sitl.soar.budget``), each turn also books the work of the mean
shear and of the gusts, and ``energy_regulation`` separates the gusts' part of the
innovation from the loop's own.

Pure: arrays in, dataclasses out. ``python -m sitl soar turns`` flies the flights and prints
the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from companion.objective import total_energy
from sitl.run.report import energy_slope
from sitl.soar.budget import WindWork

#: Bottom-height bins (m) of ``energy_map``, as (low, high) edges.
DEFAULT_BINS = (0.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, math.inf)


@dataclass(frozen=True)
class Turn:
    """One full turn of the heading: times (s), its lowest height (m), energies (m): at its start
    and end, and its mean over the turn (what a least-squares slope over many turns sees).
    With a wind budget (``sitl.soar.budget``) also the mean shear's and the gusts' work over
    the turn (m) and the turn's mean of the gusts' cumulative work (m); NaN without one."""

    t_start: float
    t_end: float
    z_bottom: float
    e_start: float
    e_end: float
    e_mean: float
    shear_work: float = math.nan
    gust_work: float = math.nan
    gust_level: float = math.nan

    @property
    def delta_e(self) -> float:
        return self.e_end - self.e_start

    @property
    def rest_work(self) -> float:
        """What the wind budget leaves of the energy change (m): drag and the vertical air."""
        return self.delta_e - self.shear_work - self.gust_work


@dataclass(frozen=True)
class EnergyBin:
    """The turns whose bottom lies in [low, high) m: how many, their mean and spread of delta e (m)."""

    low: float
    high: float
    count: int
    mean_delta_e: float
    sd_delta_e: float
    share: float  # of all turns pooled


def turns(t: np.ndarray, z: np.ndarray, V: np.ndarray, psi: np.ndarray, g: float = 9.80665,
          min_samples: int = 10, work: WindWork | None = None) -> list[Turn]:
    """The flight's complete turns, either way round (``psi``: heading in rad, any wrap), with
    each turn's share of ``work`` (the flight's wind budget, ``sitl.soar.budget.wind_work``)
    when it is given.

    The partial turns at the start and at the end are left out (so a ditched flight's last
    turn, the one that met the sea, is not among them); so is a "turn" of fewer than
    ``min_samples`` samples (a heading that swings back and forth across a boundary)."""
    t, z, V, psi = (np.asarray(a, dtype=float) for a in (t, z, V, psi))
    if not len(t) == len(z) == len(V) == len(psi):
        raise ValueError("turns: t, z, V and psi must have one sample each")
    if work is not None and not len(work.shear) == len(work.gust) == len(t):
        raise ValueError("turns: the wind work must have one sample per sample of t")
    if len(t) < 2:
        return []
    unwrapped = np.unwrap(psi)
    direction = 1.0 if unwrapped[-1] >= unwrapped[0] else -1.0
    index = np.floor(direction * (unwrapped - unwrapped[0]) / (2.0 * math.pi)).astype(int)
    e = total_energy(V, z, g)
    out = []
    for k in range(1, int(index.max())):
        rows = np.flatnonzero(index == k)
        if len(rows) < min_samples:
            continue
        # to the next turn's first sample, so that the turns' energy changes add up
        first, last = rows[0], min(rows[-1] + 1, len(t) - 1)
        budget = {}
        if work is not None:
            budget = dict(shear_work=float(work.shear[last] - work.shear[first]),
                          gust_work=float(work.gust[last] - work.gust[first]), gust_level=float(work.gust[rows].mean()))
        out.append(Turn(t_start=float(t[first]), t_end=float(t[last]), z_bottom=float(z[first:last + 1].min()),
                        e_start=float(e[first]), e_end=float(e[last]), e_mean=float(e[rows].mean()), **budget))
    return out


def energy_map(pooled: Sequence[Turn], edges: Sequence[float] = DEFAULT_BINS) -> list[EnergyBin]:
    """The pooled turns binned by bottom height; empty bins are left out."""
    if list(edges) != sorted(edges) or len(edges) < 2:
        raise ValueError(f"energy map bin edges must be increasing, got {list(edges)}")
    bottoms = np.array([tr.z_bottom for tr in pooled])
    gains = np.array([tr.delta_e for tr in pooled])
    out = []
    for low, high in zip(edges[:-1], edges[1:]):
        chosen = (bottoms >= low) & (bottoms < high)
        if chosen.any():
            out.append(EnergyBin(low=low, high=high, count=int(chosen.sum()), mean_delta_e=float(gains[chosen].mean()),
                                 sd_delta_e=float(gains[chosen].std()), share=float(chosen.mean())))
    return out


def alternation(sequence: Sequence[Turn]) -> float:
    """The correlation of each turn's delta e with the next one's (one flight's turns, in order).

    Near -1: the loop alternates a gaining turn with a losing one (a period-two loop), near 0:
    the gains are independent, NaN: fewer than three turns."""
    gains = np.array([tr.delta_e for tr in sequence])
    if len(gains) < 3 or np.std(gains[:-1]) == 0 or np.std(gains[1:]) == 0:
        return math.nan
    return float(np.corrcoef(gains[:-1], gains[1:])[0, 1])


@dataclass(frozen=True)
class EnergyRegulation:
    """How a loop's turns regulate their energy level, the turn's mean energy m:
    m_next - m = restoring (m - mean) + innovation.

    ``restoring`` is -1 for a loop that puts every turn back on its mean level whatever the
    last one was (deadbeat), 0 for one that does not respond to its level at all (a random
    walk), below -1 for one that overshoots (towards the alternation, -2). ``innovation_sd``
    (m) is the spread of what is left: the change of level from one turn to the next that the
    level does not explain. ``changes`` is how many turn-to-turn changes were fitted,
    ``period_s`` the mean duration of a turn.

    With the turns' wind budget the fit is also made with the gusts' work in it,
    m_next - m = restoring (m - mean) + gust_share dG + innovation, dG the change of the turns'
    mean cumulative gust work: ``gust_sd`` (m) is the spread of dG, ``gust_share`` how much of
    it still shows in the level (1: all of it, 0: the loop made up for it within the turn, or
    the gust gave it back), and ``harvest_innovation_sd`` (m) what is left then: the scatter
    of the loop's own harvest and drag. All three are NaN without a budget."""

    changes: int
    restoring: float
    innovation_sd: float
    period_s: float
    gust_sd: float = math.nan
    gust_share: float = math.nan
    harvest_innovation_sd: float = math.nan


def energy_regulation(flights: Sequence[Sequence[Turn]]) -> EnergyRegulation | None:
    """The least-squares fit of each turn's change of level to the next on its level, about each
    flight's own mean (flights pooled, in any number; each flight's turns in order); None with
    fewer than three changes in all."""
    start, gain, gust, spans = [], [], [], []
    for sequence in flights:
        if len(sequence) < 2:
            continue
        level = np.array([tr.e_mean for tr in sequence])
        start += list(level[:-1] - level.mean())
        gain += list(np.diff(level))
        gust += list(np.diff([tr.gust_level for tr in sequence]))
        spans += [tr.t_end - tr.t_start for tr in sequence]
    if len(start) < 3 or not np.any(start):
        return None
    x, y, dG = np.array(start), np.array(gain), np.array(gust)
    coefficients, residual = _fit([x], y)
    with_gust = {}
    if np.all(np.isfinite(dG)) and dG.std() > 1e-6:  # smooth air books float noise only
        gust_coefficients, gust_residual = _fit([x, dG], y)
        with_gust = dict(gust_sd=float(dG.std()), gust_share=float(gust_coefficients[1]),
                         harvest_innovation_sd=float(gust_residual.std()))
    return EnergyRegulation(changes=len(x), restoring=float(coefficients[0]), innovation_sd=float(residual.std()),
                            period_s=float(np.mean(spans)), **with_gust)


def _fit(columns: list[np.ndarray], y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least squares of y on the columns and a constant: (coefficients, residual)."""
    design = np.column_stack(columns + [np.ones_like(y)])
    coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
    return coefficients, y - design @ coefficients


def slope_floor(innovation_sd: float, period_s: float, window_s: float = 200.0) -> float:
    """The spread (m/s) of a window's least-squares energy slope for a loop whose energy level
    is an independent draw of sd ``innovation_sd`` each turn of ``period_s``: the best a loop can
    do that restores its level every turn but cannot stop a turn's own gain from scattering.
    (The slope of n independent levels spread evenly over the window T has the sd
    sigma sqrt(12 / (n (n^2 - 1))) n / T, about sigma sqrt(12 / n) / T.)"""
    if not (innovation_sd >= 0 and period_s > 0 and window_s > 0):
        raise ValueError(f"slope floor needs innovation_sd >= 0, period_s > 0 and window_s > 0, got "
                         f"{innovation_sd}, {period_s}, {window_s}")
    n = window_s / period_s
    if n < 2:
        return math.inf
    return innovation_sd * math.sqrt(12.0 / (n * (n * n - 1.0))) * n / window_s


def share_at_or_above(least: float, sd: float) -> float:
    """The share of a loop's window slopes at or above ``least`` (m/s) when they spread normally
    with ``sd`` about zero (a loop energy-neutral on average)."""
    if sd == 0:
        return float(least <= 0)
    return 0.5 * (1.0 + math.erf(-least / (sd * math.sqrt(2.0)))) if math.isfinite(sd) else 0.5


def window_slopes(t: np.ndarray, e: np.ndarray, window_s: float = 200.0, step_s: float = 100.0,
                  t_end: float | None = None, start_s: float = 100.0) -> list[float]:
    """The least-squares energy slope (m/s) of each ``window_s`` window ending at start_s +
    window_s, then every ``step_s``, up to ``t_end`` (the ditch: only what was flown)."""
    if not (window_s > 0 and step_s > 0):
        raise ValueError(f"window slopes need window_s and step_s > 0, got {window_s}, {step_s}")
    t, e = np.asarray(t, dtype=float), np.asarray(e, dtype=float)
    last = t[-1] if t_end is None else min(t_end, t[-1])
    out = []
    end = start_s + window_s
    while end <= last + 0.1:  # the last sample of a flight of whole seconds is one tick short
        slope, _ = energy_slope(t, e, window_s, t_end=end)
        if slope is not None:
            out.append(slope)
        end += step_s
    return out


def end_slopes(t: np.ndarray, e: np.ndarray, window_s: float, start_s: float,
               multiples: Sequence[float] = (1.0, 1.5, 2.0, 2.5)) -> dict[float, float | None]:
    """The least-squares energy slope (m/s) over the flight's last window_s times each multiple,
    for each such window that starts at ``start_s`` or later (the start's transient left out):
    whether a loop that fails the criterion's window is losing energy or only wandering."""
    t = np.asarray(t, dtype=float)
    span = t[-1] - start_s
    return {m * window_s: energy_slope(t, e, m * window_s)[0] for m in multiples if m * window_s <= span + 0.1}


def map_text(bins: Sequence[EnergyBin]) -> str:
    """The map as a fixed-width table."""
    lines = ["bottom (m)   turns  share  mean de (m)  sd de (m)"]
    for b in bins:
        span = f"{b.low:g}-{b.high:g}" if math.isfinite(b.high) else f">= {b.low:g}"
        lines.append(f"{span:<11} {b.count:6d} {100 * b.share:5.1f}% {b.mean_delta_e:+12.2f} {b.sd_delta_e:10.2f}")
    return "\n".join(lines)


def turns_figure(pooled: Sequence[Turn], first_flight: Sequence[Turn], path, title: str = ""):
    """Two panels: every pooled turn's energy change against its bottom height (with the bin
    means), and the first flight's energy change turn after turn (the alternation). A third
    when the turns carry a wind budget: the first flight's energy and the budget's three
    parts summed turn after turn (the shear's work, the gusts' and the rest)."""
    from pathlib import Path

    from sitl.figures import _pyplot

    plt = _pyplot()
    budget = bool(first_flight) and all(math.isfinite(tr.gust_work) for tr in first_flight)
    fig, axes = plt.subplots(1, 3 if budget else 2, figsize=(18 if budget else 12, 4.2))
    left, right = axes[0], axes[1]
    left.scatter([tr.z_bottom for tr in pooled], [tr.delta_e for tr in pooled], s=6, alpha=0.35, color="tab:blue",
                 label=f"{len(pooled)} turns")
    bins = energy_map(pooled)
    centres = [0.5 * (b.low + min(b.high, b.low + 2.0)) for b in bins]
    left.errorbar(centres, [b.mean_delta_e for b in bins], yerr=[b.sd_delta_e for b in bins], color="black",
                  marker="o", capsize=3, label="bin mean +- sd")
    left.axhline(0.0, color="grey", lw=0.8)
    left.set(xlabel="turn's lowest height (m)", ylabel="energy change over the turn (m)")
    left.legend(loc="upper right")
    index = np.arange(1, len(first_flight) + 1)
    right.plot(index, [tr.delta_e for tr in first_flight], marker=".", color="tab:red")
    right.axhline(0.0, color="grey", lw=0.8)
    right.set(xlabel="turn (first flight)", ylabel="energy change over the turn (m)",
              title=f"turn-to-turn correlation {alternation(first_flight):+.2f}")
    if budget:
        shear = np.cumsum([tr.shear_work for tr in first_flight])
        gust = np.cumsum([tr.gust_work for tr in first_flight])
        change = np.cumsum([tr.delta_e for tr in first_flight])
        ax = axes[2]
        ax.plot(index, change, color="black", label="energy change")
        ax.plot(index, shear, color="tab:green", label="mean shear's work")
        ax.plot(index, gust, color="tab:orange", label="gusts' work")
        ax.plot(index, np.cumsum([tr.rest_work for tr in first_flight]), color="tab:purple",
                label="rest (drag, vertical air)")
        ax.axhline(0.0, color="grey", lw=0.8)
        ax.set(xlabel="turn (first flight)", ylabel="summed over the turns so far (m)", title="energy budget")
        ax.legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
