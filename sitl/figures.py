"""Paper-style figures of flown trajectories: energies, the 3-D path, and z, V, bank against time.

Every figure takes a list of ``Series`` so ESC1, ESC2 and the optimal baseline overlay on
one set of axes as in the paper. Series come from the offline reproduction, the optimal
solver or a decoded tlog; this module knows nothing of where they came from.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from companion.objective import G

# Mass used to turn specific energies (m) into energies (J) on the plots: the paper's bird.
ALBATROSS_MASS_KG = 8.5


@dataclass
class Series:
    """One flight in SI units and the paper's ENU frame; ``phi_flown`` optional."""

    label: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    V: np.ndarray
    phi: np.ndarray  # commanded bank, rad
    phi_flown: np.ndarray | None = None

    @classmethod
    def from_states(cls, label: str, t: np.ndarray, states: np.ndarray, phi: np.ndarray) -> "Series":
        return cls(label, t, states[0], states[1], states[2], states[3], phi)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def energy_figure(series: list[Series], path: Path, title: str = "", mass: float = ALBATROSS_MASS_KG) -> Path:
    """Potential, kinetic and total energy (kJ) against time, one column per energy."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), sharex=True)
    for s in series:
        pe = mass * G * s.z / 1e3
        ke = 0.5 * mass * s.V**2 / 1e3
        for ax, values in zip(axes, (pe, ke, pe + ke)):
            ax.plot(s.t, values, label=s.label)
    for ax, name in zip(axes, ("potential energy PE", "kinetic energy KE", "total energy TE")):
        ax.set_title(name)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("kJ")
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
        ax.scatter([s.x[0]], [s.y[0]], [s.z[0]], color=line.get_color(), marker="o")
    ax.set_xlabel("x East (m)")
    ax.set_ylabel("y North (m)")
    ax.set_zlabel("z (m)")
    ax.legend()
    ax.set_title(title or "trajectory (o: start; wind from North)")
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
    for ax, name in zip(axes, ("z (m)", "V (m/s)", "bank phi (deg)")):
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
    return [
        energy_figure(series, out / f"{prefix}energy.png", title),
        trajectory_figure(series, out / f"{prefix}trajectory_3d.png", title),
        states_figure(series, out / f"{prefix}z_V_phi.png", title),
    ]


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
