"""Paper-style PNG figures of one flight, drawn from the tlog's time series alone.

Three files, as the paper shows its cases: ``energy.png`` (specific PE, KE and TE against
time), ``trajectory.png`` (3-D path, East-North-Up) and ``states.png`` (height, airspeed,
commanded and flown bank against time).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sitl.run.tlog_reader import FlightLog, bank, energies, position_enu

FIGURE_FILES = ("energy.png", "trajectory.png", "states.png")

PAPER_STYLE = {
    "font.family": "serif",
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.4,
    "legend.frameon": False,
    "savefig.dpi": 150,
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def make_figures(log: FlightLog, out_dir: str | Path, title: str = "") -> list[Path]:
    """Write the three figures into ``out_dir``; return their paths."""
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    e = energies(log)
    pos = position_enu(log)
    banks = bank(log)
    paths = []
    with plt.rc_context(PAPER_STYLE):
        paths.append(_energy(plt, e, out / FIGURE_FILES[0], title))
        paths.append(_trajectory(plt, pos, out / FIGURE_FILES[1], title))
        paths.append(_states(plt, e, banks, out / FIGURE_FILES[2], title))
    return paths


def _energy(plt, e: dict, path: Path, title: str) -> Path:
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(e["t"], e["PE"], label="PE = z", color="tab:blue")
    ax.plot(e["t"], e["KE"], label="KE = V²/2g", color="tab:orange")
    ax.plot(e["t"], e["TE"], label="TE = PE + KE", color="black")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("specific energy (m)")
    ax.set_title(_title("Energy", title))
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _trajectory(plt, pos: dict, path: Path, title: str) -> Path:
    fig = plt.figure(figsize=(6.0, 5.0))
    ax = fig.add_subplot(projection="3d")
    ax.plot(pos["east"], pos["north"], pos["up"], color="tab:blue")
    ax.plot(pos["east"], pos["north"], np.zeros_like(pos["up"]), color="0.75", linewidth=0.8,
            label="ground track")
    ax.scatter([pos["east"][0]], [pos["north"][0]], [pos["up"][0]], color="green", s=20, label="start")
    ax.scatter([pos["east"][-1]], [pos["north"][-1]], [pos["up"][-1]], color="red", s=20, label="end")
    ax.set_xlabel("x, East (m)")
    ax.set_ylabel("y, North (m)")
    ax.set_zlabel("z, height (m)")
    ax.set_title(_title("Trajectory", title) + f"\n(horizontal from {pos['source']})", fontsize=9)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _states(plt, e: dict, banks: dict, path: Path, title: str) -> Path:
    fig, (az, av, ap) = plt.subplots(3, 1, sharex=True, figsize=(6.4, 6.4))
    az.plot(e["t"], e["z"], color="tab:blue")
    az.set_ylabel("z (m)")
    az.set_title(_title("Height, airspeed and bank", title))
    av.plot(e["t"], e["V"], color="tab:blue")
    av.set_ylabel("V (m/s)")
    t, roll = banks["flown"]
    ap.plot(t, np.degrees(roll), color="tab:blue", label="flown (ATTITUDE.roll)")
    if banks["setpoint"] is not None:
        ts, rs = banks["setpoint"]
        ap.plot(ts, np.degrees(rs), color="tab:red", linestyle="--", label="commanded (SET_ATTITUDE_TARGET)")
    if banks["nav_roll"] is not None:
        tn, rn = banks["nav_roll"]
        ap.plot(tn, np.degrees(rn), color="tab:green", linestyle=":", label="nav_roll (vehicle)")
    ap.set_ylabel("φ (deg)")
    ap.set_xlabel("time (s)")
    ap.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _title(what: str, title: str) -> str:
    return f"{what}: {title}" if title else what

