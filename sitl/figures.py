"""Paper-style figures of flown trajectories: energies, the 3-D path, and z, V, bank against time.

Every figure takes a list of ``Series`` so ESC1, ESC2 and the optimal baseline overlay on
one set of axes as in the paper. Series come from the offline reproduction, the optimal
solver or a decoded tlog; this module knows nothing of where they came from.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from companion.objective import total_energy

FIGURE_FILES = ("energy.png", "trajectory_3d.png", "z_V_phi.png")


@dataclass
class Series:
    """One flight in SI units and the paper's ENU frame; ``phi_flown`` optional.

    ``bank_label`` says which sign the bank arrays carry (the paper's phi offline, the
    MAVLink roll for a tlog).
    """

    label: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    V: np.ndarray
    phi: np.ndarray  # commanded bank, rad
    phi_flown: np.ndarray | None = None
    bank_label: str = "bank phi (deg, paper sign)"

    @classmethod
    def from_states(cls, label: str, t: np.ndarray, states: np.ndarray, phi: np.ndarray) -> "Series":
        return cls(label, t, states[0], states[1], states[2], states[3], phi)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def energy_figure(series: list[Series], path: Path, title: str = "") -> Path:
    """Potential, kinetic and total energy per unit weight (m) against time.

    Specific energies (PE = z, KE = V^2/2g, TE = e) need no mass, so a tlog of any
    aircraft plots the same way; multiply by m g for joules.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), sharex=True)
    for s in series:
        te = total_energy(s.V, s.z)
        for ax, values in zip(axes, (s.z, te - s.z, te)):
            ax.plot(s.t, values, label=s.label)
    for ax, name in zip(axes, ("potential energy PE = z", "kinetic energy KE = V²/2g", "total energy TE = e")):
        ax.set_title(name)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("specific energy (m)")
        ax.grid(alpha=0.3)
    axes[-1].legend()
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def trajectory_figure(series: list[Series], path: Path, title: str = "") -> Path:
    """The 3-D path: x East, y North, z up (m); the wind blows from North (+y) to South."""
    plt = _pyplot()
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for s in series:
        line, = ax.plot(s.x, s.y, s.z, label=s.label)
        ax.plot(s.x, s.y, np.zeros_like(s.z), color=line.get_color(), alpha=0.25, linewidth=0.8)
        ax.scatter([s.x[0]], [s.y[0]], [s.z[0]], color=line.get_color(), marker="o")
    ax.set_xlabel("x East (m)")
    ax.set_ylabel("y North (m)")
    ax.set_zlabel("z (m)")
    ax.legend()
    ax.set_title((f"{title}: " if title else "") + "trajectory (o: start, faint: ground track; wind from North)",
                 fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def states_figure(series: list[Series], path: Path, title: str = "") -> Path:
    """Height, airspeed and bank (commanded solid, flown dashed) against time."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for s in series:
        line, = axes[0].plot(s.t, s.z, label=s.label)
        axes[1].plot(s.t, s.V, color=line.get_color())
        axes[2].plot(s.t, np.degrees(s.phi), color=line.get_color(), label=f"{s.label} commanded")
        if s.phi_flown is not None:
            axes[2].plot(s.t, np.degrees(s.phi_flown), "--", color=line.get_color(), label=f"{s.label} flown")
    for ax, name in zip(axes, ("z (m)", "V (m/s)", series[0].bank_label if series else "bank (deg)")):
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend()
    if any(s.phi_flown is not None for s in series):
        axes[2].legend(fontsize="small")
    axes[-1].set_xlabel("t (s)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def all_figures(series: list[Series], out: Path, prefix: str = "", title: str = "") -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    energy, trajectory, states = (out / f"{prefix}{name}" for name in FIGURE_FILES)
    return [
        energy_figure(series, energy, title),
        trajectory_figure(series, trajectory, title),
        states_figure(series, states, title),
    ]


def finish(fig, axes, path: Path, title: str = "") -> Path:
    """Grid the axes, title the figure, lay it out and save it (the end of every figure here)."""
    for ax in axes:
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
