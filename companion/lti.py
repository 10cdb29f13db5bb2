"""Discrete-time linear filters built from continuous transfer functions.

A ``DiscreteLTI`` is the controllable-canonical realisation of num(s)/den(s), discretised
once by Tustin's bilinear transform (so filter poles and the integrator keep their
continuous character at any step), then stepped one sample at a time. The two
transforms are a few lines of numpy here (scipy's tf2ss and cont2discrete give the same
matrices, a test checks it) so the companion starts without importing scipy. It can hold N systems of the
same order at once, one per run, so a batch of simulations steps every filter in a
single vectorised operation.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

TransferFunction = tuple[Sequence[float], Sequence[float]]


class DiscreteLTI:
    """N single-input single-output systems x' = A x + B u, y = C x + D u at step dt."""

    def __init__(self, systems: Sequence[TransferFunction], dt: float) -> None:
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if not systems:
            raise ValueError("DiscreteLTI needs at least one transfer function")
        mats = []
        for num, den in systems:
            num = np.atleast_1d(np.asarray(num, dtype=float))
            den = np.atleast_1d(np.asarray(den, dtype=float))
            if len(num) > len(den):
                raise ValueError(f"transfer function {num.tolist()}/{den.tolist()} is improper")
            mats.append(bilinear(*state_space(num, den), dt))
        orders = {m[0].shape[0] for m in mats}
        if len(orders) != 1:
            raise ValueError(f"all systems of one DiscreteLTI must share an order, got {sorted(orders)}")
        self.dt = dt
        self.A = np.stack([m[0] for m in mats])  # (N, n, n)
        self.B = np.stack([m[1] for m in mats])  # (N, n)
        self.C = np.stack([m[2] for m in mats])  # (N, n)
        self.D = np.array([m[3] for m in mats])  # (N,)
        self.x = np.zeros_like(self.B)

    @classmethod
    def from_tf(cls, num: Sequence[float], den: Sequence[float], dt: float) -> "DiscreteLTI":
        """One system num(s)/den(s), coefficients in descending powers of s."""
        return cls([(num, den)], dt)

    @property
    def count(self) -> int:
        return self.A.shape[0]

    @property
    def order(self) -> int:
        return self.A.shape[1]

    def step(self, u: float | np.ndarray) -> np.ndarray:
        """Output at this sample for input u, then advance the state by one step."""
        u = np.asarray(u, dtype=float)
        y = np.einsum("ki,ki->k", self.C, self.x) + self.D * u
        self.x = np.einsum("kij,kj->ki", self.A, self.x) + self.B * u[..., None]
        return y

    def settle(self, u: float | np.ndarray) -> None:
        """Put the state where a constant input u would have left it (needs no pole at z = 1)."""
        u = np.broadcast_to(np.asarray(u, dtype=float), (self.count,))
        eye = np.eye(self.order)
        self.x = np.stack([np.linalg.solve(eye - A, B * ui) for A, B, ui in zip(self.A, self.B, u)])

    def set_output(self, y: float | np.ndarray) -> None:
        """Choose the least-norm state whose output, with zero input, is y."""
        y = np.broadcast_to(np.asarray(y, dtype=float), (self.count,))
        self.x = np.stack([C * yi / (C @ C) for C, yi in zip(self.C, y)])



def state_space(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Controllable canonical form (A, B, C, D) of a proper num(s)/den(s), as scipy's tf2ss."""
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    if den.size == 0 or den[0] == 0:
        raise ValueError("transfer function denominator is zero")
    num, den = num / den[0], den / den[0]
    n = den.size - 1
    num = np.concatenate([np.zeros(n + 1 - num.size), num]) if num.size else np.zeros(n + 1)
    D = float(num[0])
    if n == 0:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), D
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros(n)
    B[0] = 1.0
    C = num[1:] - D * den[1:]
    return A, B, C, D


def bilinear(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: float,
             dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Tustin discretisation of (A, B, C, D) at step dt, as scipy's cont2discrete 'bilinear'."""
    n = A.shape[0]
    left = np.eye(n) - 0.5 * dt * A
    Ad = np.linalg.solve(left, np.eye(n) + 0.5 * dt * A)
    Bd = np.linalg.solve(left, dt * B)
    Cd = np.linalg.solve(left.T, C)
    return Ad, Bd, Cd, D + 0.5 * float(C @ Bd)
