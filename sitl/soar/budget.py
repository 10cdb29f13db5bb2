"""The wind's work on a glider's energy, split between the mean shear and the gusts.

For a glider of air velocity v_a in a wind W (ground velocity = v_a + W), the specific
energy e = z + |v_a|^2 / 2g changes as

    de/dt = W_up - D |v_a| / (m g) - v_a . (dW/dt) / g

where dW/dt is the wind's change along the path: in time, and in space as the glider moves
through it. The last term is what dynamic soaring harvests. Here it is taken apart with
W = mean + gust:
- the mean part is the shear profile and its schedule (``sitl.wind.MeanWind``), which a
  loop harvests on purpose;
- the gust part is turbulence and discrete gusts, which add and take energy whatever the
  loop meant.

``wind_work`` integrates the horizontal parts of both along a flown path (m of specific
energy, cumulative from the first sample). Drag and the vertical air are what is left of
de. The plants report no vertical wind, so the vertical air cannot be split off here.
``sitl.soar.turns`` books both works per turn, and its ``energy_regulation`` asks how much
of a turn's gust work still shows in the next turn's energy level.

Pure: arrays in, arrays out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class WindWork:
    """Cumulative work (m of specific energy) since the first sample, one value per sample:
    ``shear`` by the mean wind, ``gust`` by the rest of the wind (horizontal parts only)."""

    shear: np.ndarray
    gust: np.ndarray


def wind_work(v_north: Any, v_east: Any, wind_north: Any, wind_east: Any, mean_north: Any, mean_east: Any,
              g: float = 9.80665) -> WindWork:
    """The mean wind's and the gusts' cumulative work on a flown path, from the ground velocity
    and the total and mean wind at each sample (m/s, NED, where the wind blows to).

    Each step's work is -v_a . dW / g, with v_a at the step's midpoint."""
    arrays = [np.asarray(a, dtype=float) for a in (v_north, v_east, wind_north, wind_east, mean_north, mean_east)]
    if len({a.shape for a in arrays}) != 1 or arrays[0].ndim != 1:
        raise ValueError("wind work: the velocities and winds must be 1-D arrays of one sample each")
    vn, ve, wn, we, mn, me = arrays
    an, ae = vn - wn, ve - we  # air velocity
    mid_n, mid_e = 0.5 * (an[1:] + an[:-1]), 0.5 * (ae[1:] + ae[:-1])

    def cumulative(north: np.ndarray, east: np.ndarray) -> np.ndarray:
        step = -(mid_n * np.diff(north) + mid_e * np.diff(east)) / g
        return np.concatenate([[0.0], np.cumsum(step)])

    return WindWork(shear=cumulative(mn, me), gust=cumulative(wn - mn, we - me))


def mean_wind_along(mean_wind: Any, t: Any, z: Any) -> tuple[np.ndarray, np.ndarray]:
    """(North, East) components (m/s, where it blows to) of a ``sitl.wind.MeanWind`` at each
    sample's time and height."""
    t, z = np.asarray(t, dtype=float), np.asarray(z, dtype=float)
    if mean_wind.steady:  # one profile for every sample: evaluate it on the whole array
        east, north = mean_wind.vector(0.0, z)
        return north + np.zeros_like(z), east + np.zeros_like(z)
    pairs = np.array([mean_wind.vector(float(ti), float(zi)) for ti, zi in zip(t, z)], dtype=float)
    return pairs[:, 1], pairs[:, 0]
