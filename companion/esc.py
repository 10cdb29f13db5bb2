"""Extremum-seeking controllers on the bank angle: ESC1 (classic) and ESC2 (augmented).

Both are pure discrete-time objects with one API, ``step(t, J) -> phi``: they take the
measured objective J at time t (s) and return the bank command
``phi = phi_hat + a sin(omega t)``. No I/O, no plant or wind knowledge. Their continuous
filters are the paper's transfer functions, discretised by ``companion.lti`` at the step
``dt`` the caller will use. Every parameter may be a scalar or an array of N values, in
which case the controller runs N independent loops at once (one per simulated run).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from companion.lti import DiscreteLTI, TransferFunction


def _runs(*values: Any) -> int:
    sizes = {np.size(v) for v in values if np.size(v) != 1}
    if len(sizes) > 1:
        raise ValueError(f"batched ESC parameters disagree in length: {sorted(sizes)}")
    return sizes.pop() if sizes else 1


def _per_run(value: Any, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()


class _ExtremumSeeker:
    """Dither, demodulation, the first measurement and the public API shared by both."""

    def __init__(self, a: Any, omega: Any, b: Any, phase: Any, phi_hat0: Any, n: int) -> None:
        self.a, self.omega, self.b, self.phase = (_per_run(v, n) for v in (a, omega, b, phase))
        self.phi_hat0 = _per_run(phi_hat0, n)
        self.runs = n
        self._started = False
        self.components: dict[str, np.ndarray] = {}

    def _dither(self, t: float) -> np.ndarray:
        return self.a * np.sin(self.omega * t)

    def _demodulator(self, t: float) -> np.ndarray:
        return self.b * np.sin(self.omega * t + self.phase)

    def _start(self, J: np.ndarray) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def _estimate(self, t: float, J: np.ndarray) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def reset(self) -> None:
        """Forget everything: the next ``step`` starts afresh from its measurement."""
        self._started = False

    def step(self, t: float, J: Any) -> Any:
        """Bank command (rad) for the objective J measured at time t (s)."""
        J = np.asarray(J, dtype=float)
        scalar = J.ndim == 0
        J = np.broadcast_to(J, (self.runs,))
        if not self._started:
            self._start(J)
            self._started = True
        phi_hat = self._estimate(t, J)
        dither = self._dither(t)
        phi = phi_hat + dither
        self.components["phi_hat"] = phi_hat
        self.components["dither"] = dither
        return float(phi[0]) if scalar and self.runs == 1 else phi

    @property
    def phi_hat(self) -> np.ndarray:
        return self.components.get("phi_hat", self.phi_hat0)

    def hold(self, phi_hat: Any) -> None:
        """Overwrite phi_hat (anti-windup, hand-back after an envelope takeover)."""
        self._set_estimate(_per_run(phi_hat, self.runs))

    def _set_estimate(self, phi_hat: np.ndarray) -> None:  # pragma: no cover
        raise NotImplementedError


class ClassicESC(_ExtremumSeeker):
    """ESC1: high-pass s/(s+h), demodulation b sin(omega t + phase), gain k / s.

    An optional low-pass wl/(s+wl) between demodulation and integrator (the paper
    omits it in its dynamic-soaring cases). Maximises J for k > 0.
    """

    def __init__(self, a: Any, omega: Any, b: Any, phase: Any, k: Any, h: Any, dt: float,
                 lowpass: Any = None, phi_hat0: Any = 0.0) -> None:
        n = _runs(a, omega, b, phase, k, h, phi_hat0, lowpass if lowpass is not None else 1.0)
        super().__init__(a, omega, b, phase, phi_hat0, n)
        self.dt = dt
        self.k, self.h = _per_run(k, n), _per_run(h, n)
        self.highpass = DiscreteLTI([([1.0, 0.0], [1.0, hi]) for hi in self.h], dt)
        self.lowpass = None
        if lowpass is not None:
            wl = _per_run(lowpass, n)
            self.lowpass = DiscreteLTI([([w], [1.0, w]) for w in wl], dt)
        self.integrator = DiscreteLTI([([ki], [1.0, 0.0]) for ki in self.k], dt)

    def _start(self, J: np.ndarray) -> None:
        self.highpass.settle(J)  # as if J had always been J(0): no kick at start
        if self.lowpass is not None:
            self.lowpass.settle(0.0)
        self.integrator.set_output(self.phi_hat0)

    def _estimate(self, t: float, J: np.ndarray) -> np.ndarray:
        j_hp = self.highpass.step(J)
        xi = j_hp * self._demodulator(t)
        if self.lowpass is not None:
            xi = self.lowpass.step(xi)
        self.components["J_highpassed"] = j_hp
        self.components["gradient"] = xi
        return self.integrator.step(xi)

    def _set_estimate(self, phi_hat: np.ndarray) -> None:
        self.integrator.set_output(phi_hat)
        self.components["phi_hat"] = phi_hat


class AugmentedESC(_ExtremumSeeker):
    """ESC2: Block 1 on J, demodulation b sin(omega t + phase), Block 2 gives phi_hat.

    Blocks are any proper transfer functions (num, den), one per run or one for all;
    ``AugmentedESC.paper`` builds the paper's dynamic-soaring blocks from k2, c1..c6.
    """

    def __init__(self, block1: TransferFunction | Sequence[TransferFunction],
                 block2: TransferFunction | Sequence[TransferFunction],
                 a: Any, omega: Any, b: Any, phase: Any, dt: float, phi_hat0: Any = 0.0) -> None:
        blocks1, blocks2 = _as_list(block1), _as_list(block2)
        per_run_blocks = (np.empty(len(bl)) for bl in (blocks1, blocks2) if len(bl) > 1)
        n = _runs(a, omega, b, phase, phi_hat0, *per_run_blocks)
        super().__init__(a, omega, b, phase, phi_hat0, n)
        self.dt = dt
        self.block1 = DiscreteLTI(blocks1 * n if len(blocks1) == 1 else blocks1, dt)
        self.block2 = DiscreteLTI(blocks2 * n if len(blocks2) == 1 else blocks2, dt)

    @classmethod
    def paper(cls, a: Any, omega: Any, b: Any, phase: Any, k2: Any, c1: Any, c2: Any, c3: Any,
              c4: Any, c5: Any, c6: Any, dt: float, phi_hat0: Any = 0.0) -> "AugmentedESC":
        """Block 1 = (s^2+c3^2)/((s+c4)(s+c5)(s+c6)), Block 2 = k2 (s sin c2 + c1 cos c2)/(s^2+c1^2)."""
        n = _runs(a, omega, b, phase, k2, c1, c2, c3, c4, c5, c6, phi_hat0)
        k2, c1, c2, c3, c4, c5, c6 = (_per_run(v, n) for v in (k2, c1, c2, c3, c4, c5, c6))
        block1 = [paper_block1(c3[i], c4[i], c5[i], c6[i]) for i in range(n)]
        block2 = [paper_block2(k2[i], c1[i], c2[i]) for i in range(n)]
        return cls(block1, block2, a, omega, b, phase, dt, phi_hat0)

    def _start(self, J: np.ndarray) -> None:
        self.block1.settle(J)
        self.block2.set_output(self.phi_hat0)

    def _estimate(self, t: float, J: np.ndarray) -> np.ndarray:
        shaped = self.block1.step(J)
        demodulated = shaped * self._demodulator(t)
        self.components["J_shaped"] = shaped
        self.components["gradient"] = demodulated
        return self.block2.step(demodulated)

    def _set_estimate(self, phi_hat: np.ndarray) -> None:
        self.block2.set_output(phi_hat)
        self.components["phi_hat"] = phi_hat


def paper_block1(c3: float, c4: float, c5: float, c6: float) -> TransferFunction:
    den = np.polymul(np.polymul([1.0, c4], [1.0, c5]), [1.0, c6])
    return [1.0, 0.0, c3 * c3], den.tolist()


def paper_block2(k2: float, c1: float, c2: float) -> TransferFunction:
    return [k2 * math.sin(c2), k2 * c1 * math.cos(c2)], [1.0, 0.0, c1 * c1]


def _as_list(block: Any) -> list[TransferFunction]:
    """Accept one (num, den) pair or a list of them."""
    if isinstance(block, list) and block and isinstance(block[0], tuple):
        return block
    num, den = block
    return [(num, den)]
