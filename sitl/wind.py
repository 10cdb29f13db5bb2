"""Horizontal wind-shear profiles W(z) and their gradients dW/dz (the paper's section 2).

The wind blows from North to South with speed W(z) (m/s) at height z (m) above the sea.
Every function takes an array namespace ``xp`` (numpy by default, or ``casadi``) so the
same formula serves the simulation, the batch runs and the optimal-control baseline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Protocol

import numpy as np


class WindProfile(Protocol):
    """What every shear profile offers: speed and vertical gradient at height z."""

    def speed(self, z: Any, xp: ModuleType = np) -> Any: ...

    def gradient(self, z: Any, xp: ModuleType = np) -> Any: ...


@dataclass(frozen=True)
class LogisticWind:
    """W(z) = W0 / (1 + exp(-(z - zm) / delta)): a shear layer of thickness delta at zm.

    Defaults are the paper's table "Wind model parameters".
    """

    W0: float = 7.8
    delta: float = 2.0 / 3.0
    zm: float = 5.0

    def __post_init__(self) -> None:
        if not self.delta > 0:
            raise ValueError(f"logistic wind: delta must be > 0, got {self.delta}")

    def speed(self, z: Any, xp: ModuleType = np) -> Any:
        return self.W0 / (1.0 + xp.exp(-(z - self.zm) / self.delta))

    def gradient(self, z: Any, xp: ModuleType = np) -> Any:
        # d/dz of the logistic written with one exp to stay finite far from zm.
        e = xp.exp(-xp.fabs(z - self.zm) / self.delta)
        return self.W0 / self.delta * e / (1.0 + e) ** 2


@dataclass(frozen=True)
class LogarithmicWind:
    """W(z) = V_ref ln(z / z0) / ln(z_ref / z0), the boundary-layer profile.

    The formula is undefined at z <= z0 (it goes to -inf and then NaN). Below
    ``z_floor`` the profile is held constant: W(z) = W(z_floor) and dW/dz = 0, down to
    the sea and below it. This keeps the wind finite and continuous, and it is what a
    real sensor would see skimming the waves: a slow, nearly uniform layer. The floor
    must lie above z0 so the held value is a positive wind.
    Defaults are the paper's table "Wind model parameters".
    """

    V_ref: float = 15.0
    z_ref: float = 10.0
    z0: float = 0.03
    z_floor: float = 0.1

    def __post_init__(self) -> None:
        if not self.z0 > 0:
            raise ValueError(f"logarithmic wind: z0 must be > 0, got {self.z0}")
        if not self.z_ref > self.z0:
            raise ValueError(f"logarithmic wind: z_ref ({self.z_ref}) must exceed z0 ({self.z0})")
        if not self.z_floor > self.z0:
            raise ValueError(
                f"logarithmic wind: z_floor ({self.z_floor}) must exceed z0 ({self.z0})"
            )

    @property
    def _scale(self) -> float:
        return self.V_ref / math.log(self.z_ref / self.z0)

    def speed(self, z: Any, xp: ModuleType = np) -> Any:
        return self._scale * xp.log(xp.fmax(z, self.z_floor) / self.z0)

    def gradient(self, z: Any, xp: ModuleType = np) -> Any:
        above = z > self.z_floor
        return self._scale / xp.fmax(z, self.z_floor) * above


@dataclass(frozen=True)
class CalmAir:
    """No wind at all: the reference for glide and drag tests."""

    def speed(self, z: Any, xp: ModuleType = np) -> Any:
        return 0.0 * z

    def gradient(self, z: Any, xp: ModuleType = np) -> Any:
        return 0.0 * z


PROFILES = {"logistic": LogisticWind, "log": LogarithmicWind, "calm": CalmAir}


def make_wind(name: str, **params: float) -> WindProfile:
    """Build a profile by its CLI name (logistic, log, calm) with optional parameters."""
    try:
        cls = PROFILES[name]
    except KeyError:
        raise ValueError(f"unknown wind profile {name!r}; choose one of {sorted(PROFILES)}") from None
    return cls(**params)
