"""The two objectives of the paper (section 4), measured from telemetry, and their noise.

J1, the energy gain from the wind, needs Wdot along the flight; J2, the total specific
energy, needs only airspeed and height. Neither uses a model of the wind: Wdot is
whatever the caller measured or estimated. Functions work on floats or on numpy arrays.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

#: Gravity as the paper sets it (table "Parametric characteristics").
G = 9.8


def energy_gain(V: Any, gamma: Any, psi: Any, wind_rate: Any, g: float = G, xp: Any = np) -> Any:
    """J1 = -V Wdot cos(gamma) sin(psi) / g, as the paper defines it (m/s).

    ``xp`` supplies cos/sin (numpy, or casadi for the optimal baseline).
    """
    return -V * wind_rate * xp.cos(gamma) * xp.sin(psi) / g


def total_energy(V: Any, z: Any, g: float = G) -> Any:
    """J2 = e = z + V^2 / (2 g): total specific energy (m)."""
    return z + V * V / (2.0 * g)


def j1(sample: Any) -> Any:
    return energy_gain(sample.V, sample.gamma, sample.psi, sample.wind_rate)


def j2(sample: Any) -> Any:
    return total_energy(sample.V, sample.z)


OBJECTIVES: dict[str, Callable[[Any], Any]] = {"j1": j1, "j2": j2}


class UniformDisturbance:
    """J_measured = J (1 + u), u uniform in [-fraction, +fraction] (the paper's case 5: 5 %)."""

    def __init__(self, fraction: float = 0.05, seed: int | None = 0) -> None:
        if not 0 <= fraction < 1:
            raise ValueError(f"disturbance fraction must be in [0, 1), got {fraction}")
        self.fraction = fraction
        self.rng = np.random.default_rng(seed)

    def __call__(self, J: Any) -> Any:
        u = self.rng.uniform(-self.fraction, self.fraction, size=np.shape(J))
        out = J * (1.0 + u)
        return float(out) if np.ndim(J) == 0 else out
