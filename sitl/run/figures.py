"""Paper-style figures of one flight drawn from its tlog alone (standard messages only).

An adapter: the decoded FlightLog becomes a ``sitl.figures.Series`` on the height's time
base, so a headless run, an ArduPlane log and the offline reproduction share one set of
plotting functions. The bank shown is the MAVLink roll (NED sign), commanded from the
logged setpoints (or the vehicle's nav_roll) and flown from ATTITUDE.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sitl.figures import FIGURE_FILES, Series, all_figures
from sitl.run.tlog_reader import FlightLog, bank, energies, position_enu

__all__ = ["FIGURE_FILES", "flight_series", "make_figures"]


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


def make_figures(log: FlightLog, out_dir: str | Path, title: str = "") -> list[Path]:
    """Write the three figures into ``out_dir``; return their paths."""
    return all_figures([flight_series(log, title or "flight")], Path(out_dir), title=title)
