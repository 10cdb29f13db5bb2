"""Paper-style figures of one flight drawn from its tlog alone (standard messages only).

An adapter: the decoded FlightLog becomes a ``sitl.figures.Series`` on the height's time
base, so a headless run, an ArduPlane log and the offline reproduction share one set of
plotting functions. The bank shown is the MAVLink roll (NED sign), commanded from the
logged setpoints (or the vehicle's nav_roll) and flown from ATTITUDE.

Two more figures appear when the log has what they show: ``energy_per_cycle.png`` (the
energy gained over each closed soaring cycle, and e at each cycle's start) when at least
one cycle closed, and ``adaptation.png`` (each value the companion reported per cycle,
against time) when the tlog holds the companion's NAMED_VALUE_FLOAT messages.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sitl.figures import FIGURE_FILES, Series, _pyplot, _save, all_figures, finish
from sitl.run.tlog_reader import FlightLog, bank, energies, named_values, position_enu

__all__ = ["CYCLE_FIGURE_FILES", "FIGURE_FILES", "adaptation_figure", "energy_per_cycle_figure",
           "flight_series", "make_figures"]

#: written only when the log has cycles / named values (FIGURE_FILES are always written)
CYCLE_FIGURE_FILES = ("energy_per_cycle.png", "adaptation.png")


def _on(t: np.ndarray, trace: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    if trace is None or len(trace[0]) == 0:
        return np.full_like(t, np.nan)
    return np.interp(t, trace[0], trace[1])


def flight_series(log: FlightLog, label: str = "flight") -> Series:
    e = energies(log)
    pos = position_enu(log)
    banks = bank(log)
    t = e["t"]
    commanded = banks["setpoint"] if banks["setpoint"] is not None else banks["nav_roll"]
    return Series(label=label, t=t, x=_on(t, (pos["t"], pos["east"])), y=_on(t, (pos["t"], pos["north"])),
                  z=e["z"], V=e["V"], phi=_on(t, commanded), phi_flown=_on(t, banks["flown"]),
                  bank_label="roll (deg, MAVLink sign)")


def energy_per_cycle_figure(cycles: list[dict], path: Path, title: str = "",
                            energy: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """Top: delta_e of each cycle (m), a bar ending at the cycle's end time and as wide as
    the cycle; bottom: e at each cycle's start (and at the last one's end), over e(t) when
    given. ``cycles`` are ``CycleSummary.as_dict()`` rows."""
    plt = _pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    t_end = np.array([c["t_end"] for c in cycles], dtype=float)
    period = np.array([c["period"] for c in cycles], dtype=float)
    delta = np.array([c["delta_e"] for c in cycles], dtype=float)
    top.bar(t_end, delta, width=-0.9 * period, align="edge",
            color=["tab:green" if d >= 0 else "tab:red" for d in delta])
    top.axhline(0.0, color="k", linewidth=0.8)
    top.set_ylabel("Δe over the cycle (m)")
    top.set_title("energy gained per soaring cycle (bar spans the cycle, ends at its end)", fontsize=9)
    if energy is not None:
        bottom.plot(energy[0], energy[1], color="0.7", linewidth=0.8, label="e(t)")
    t_marks = [c["t_start"] for c in cycles] + [cycles[-1]["t_end"]]
    e_marks = [c["e_start"] for c in cycles] + [cycles[-1]["e_end"]]
    bottom.plot(t_marks, e_marks, "o-", color="tab:blue", label="e at each cycle start")
    bottom.set_ylabel("e = z + V²/2g (m)")
    bottom.set_xlabel("t (s)")
    bottom.legend(fontsize="small")
    return finish(fig, (top, bottom), path, title)


def adaptation_figure(values: dict[str, tuple[np.ndarray, np.ndarray]], path: Path,
                      title: str = "") -> Path | None:
    """One panel per named value except ``cycle`` (its index), value against time, held
    between reports; None (nothing written) when no other value is there."""
    names = sorted(n for n in values if n != "cycle")
    if not names:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 1.2 + 1.6 * len(names)), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        t, v = values[name]
        ax.step(t, v, where="post", color="tab:blue")
        ax.plot(t, v, "o", color="tab:blue", markersize=3)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title("values the companion reported per cycle (NAMED_VALUE_FLOAT)", fontsize=9)
    axes[-1, 0].set_xlabel("t (s)")
    if title:
        fig.suptitle(title)
    height = fig.get_figheight()  # fixed margins: tight_layout costs a second with many panels
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.55 / height, top=1.0 - 0.75 / height, hspace=0.25)
    return _save(fig, path)


def make_figures(log: FlightLog, out_dir: str | Path, title: str = "",
                 cycles: list[dict] | None = None) -> list[Path]:
    """Write the three figures into ``out_dir``, and the cycle and adaptation figures when
    the log has cycles / named values; return their paths. ``cycles`` (``flight_cycles``
    rows) are found in the log when not given."""
    out = Path(out_dir)
    paths = all_figures([flight_series(log, title or "flight")], out, title=title)
    if cycles is None:
        from sitl.run.report import flight_cycles

        cycles = flight_cycles(log)
    if cycles:
        e = energies(log)
        paths.append(energy_per_cycle_figure(cycles, out / CYCLE_FIGURE_FILES[0], title, (e["t"], e["TE"])))
    adapted = adaptation_figure(named_values(log), out / CYCLE_FIGURE_FILES[1], title)
    if adapted is not None:
        paths.append(adapted)
    return paths
