"""ESC1 and ESC2 on the textbook problems of the paper's section 3, and their API.

Neither example gives every constant (b, k and phase for the classic one, b for the
augmented one); the values chosen here are stated in each test.
"""

import math

import numpy as np
import pytest

from companion.esc import AugmentedESC, ClassicESC, paper_block1, paper_block2
from companion.lti import DiscreteLTI


def quartic(theta):
    return -theta**4 + 8 / 15 * theta**3 + 5 / 6 * theta**2 + 10


def test_classic_example_finds_the_global_maximum():
    """Plant x1' = -x1 + x2, x2' = x2 + u, u = -x1 - 4 x2 + theta (DC gain 1/4).

    J is the quartic of the plant's steady-state-normalised output 4 x1 (so the static
    map is J(theta)). a 0.5, omega 0.1, high-pass 0.03, low-pass 0.01, theta_hat(0) -1,
    2000 s; chosen: b 1, k 0.02, phase 0. The large dither carries theta_hat past the
    local maximum at -0.48 to the global one; with a = 0.5 on a quartic the averaged
    optimum is biased (O(a^2)) below 0.88, so theta_hat settles near 0.75.
    """
    dt = 0.05
    esc = ClassicESC(a=0.5, omega=0.1, b=1.0, phase=0.0, k=0.02, h=0.03, lowpass=0.01, dt=dt, phi_hat0=-1.0)
    x1 = x2 = 0.0
    theta = -1.0
    J_tail, theta_hat_tail = [], []
    steps = int(2000 / dt)
    for i in range(steps):
        t = i * dt
        J = quartic(4 * x1)
        theta = esc.step(t, J)
        u = -x1 - 4 * x2 + theta
        x1, x2 = x1 + dt * (-x1 + x2), x2 + dt * (x2 + u)
        if t > 2000 - 2 * math.pi / 0.1:
            J_tail.append(J)
            theta_hat_tail.append(float(esc.phi_hat[0]))
    theta_hat = np.mean(theta_hat_tail)
    assert theta_hat == pytest.approx(0.88, abs=0.15)
    assert theta_hat > 0.5  # well past the local maximum at -0.48
    assert quartic(theta_hat) == pytest.approx(10.41, abs=0.05)  # the objective at the estimate
    assert max(J_tail) == pytest.approx(10.41, abs=0.02)  # J touches J* as theta sweeps past 0.88


def test_augmented_example_tracks_a_moving_optimum():
    """Fi = (s-1)/(s^2+3s+2), Fo = 1/(s+1), J = J*(t) + (theta_i - theta*(t))^2.

    Blocks s/(s+5) and 50(s-4)/(s-0.01), omega 5, a 0.05, phase 0.8 (demodulation
    b sin(omega t + phase)), 80 s; chosen: b 1. theta_i, the input after Fi, tracks
    theta*(t) = 0.01 e^{0.01 t} and J tracks J*(t) = 0.01 u(t - 10).
    """
    dt = 1e-3
    esc = AugmentedESC(([1.0, 0.0], [1.0, 5.0]), ([50.0, -200.0], [1.0, -0.01]),
                       a=0.05, omega=5.0, b=1.0, phase=0.8, dt=dt)
    Fi = DiscreteLTI.from_tf([1, -1], [1, 3, 2], dt)
    Fo = DiscreteLTI.from_tf([1], [1, 1], dt)
    theta = 0.0
    period = int(round(2 * math.pi / 5 / dt))
    errors, J_err, window_e, window_J = [], [], [], []
    for i in range(int(80 / dt)):
        t = i * dt
        theta_i = float(Fi.step(theta)[0])
        theta_star = 0.01 * math.exp(0.01 * t)
        J_star = 0.01 * (t >= 10)
        J = float(Fo.step(J_star + (theta_i - theta_star) ** 2)[0])
        theta = esc.step(t, J)
        window_e.append(theta_i - theta_star)
        window_J.append(J - J_star)
        if len(window_e) == period:  # average out the dither, one period at a time
            if t > 40:
                errors.append(np.mean(window_e))
                J_err.append(np.mean(window_J))
            window_e, window_J = [], []
    assert max(abs(e) for e in errors) < 0.003  # theta* grows from 0.015 to 0.022 meanwhile
    assert max(abs(e) for e in J_err) < 5e-4


def test_dither_is_added_to_phi_hat_and_filters_start_settled():
    esc = ClassicESC(a=0.2, omega=5.0, b=0.8, phase=-1.9, k=1.8, h=0.4, dt=0.01, phi_hat0=0.1)
    phi = esc.step(0.3, 25.0)
    assert esc.components["J_highpassed"][0] == pytest.approx(0.0, abs=1e-12)  # no kick from J(0)
    assert phi == pytest.approx(0.1 + 0.2 * math.sin(5.0 * 0.3))


def test_esc2_paper_blocks_are_the_papers_transfer_functions():
    num, den = paper_block1(1.5, 0.1, 8.8, 8.1)
    assert num == [1.0, 0.0, 2.25]
    assert np.allclose(den, np.poly([-0.1, -8.8, -8.1]))
    num, den = paper_block2(1.5, 8.2, 1.8)
    assert np.allclose(num, [1.5 * math.sin(1.8), 1.5 * 8.2 * math.cos(1.8)])
    assert den == [1.0, 0.0, 8.2**2]


def test_discretisation_matches_continuous_response():
    """Tustin high-pass vs its exact step response e^{-h t}."""
    f = DiscreteLTI.from_tf([1.0, 0.0], [1.0, 0.4], 0.01)
    y = [float(f.step(1.0)[0]) for _ in range(300)]
    t = np.arange(300) * 0.01
    assert np.allclose(y[1:], np.exp(-0.4 * t[1:]), atol=3e-3)


def test_batch_runs_equal_single_runs():
    params = dict(a=[0.4, 0.8], omega=[1.0, 0.8], b=[1.8, 1.5], phase=[-0.8, -2.2], k2=[1.5, 1.3],
                  c1=[8.2, 2.3], c2=[1.8, 9.3], c3=[1.5, 1.0], c4=[0.1, 0.4], c5=[8.8, 3.5], c6=[8.1, 3.0])
    batch = AugmentedESC.paper(dt=0.02, **params)
    singles = [AugmentedESC.paper(dt=0.02, **{k: v[i] for k, v in params.items()}) for i in range(2)]
    rng = np.random.default_rng(1)
    for k in range(200):
        J = rng.normal(size=2)
        out = batch.step(k * 0.02, J)
        for i, esc in enumerate(singles):
            assert out[i] == pytest.approx(esc.step(k * 0.02, J[i]), rel=1e-12, abs=1e-14)


def test_hold_sets_phi_hat():
    esc = ClassicESC(a=0.1, omega=1.0, b=1.0, phase=0.0, k=1.0, h=1.0, dt=0.01)
    esc.step(0.0, 1.0)
    esc.hold(0.5)
    assert esc.phi_hat[0] == pytest.approx(0.5)
    assert esc.step(0.01, 1.0) == pytest.approx(0.5 + 0.1 * math.sin(0.01), abs=1e-3)


def test_mismatched_batch_sizes_are_rejected():
    with pytest.raises(ValueError, match="disagree"):
        ClassicESC(a=[0.1, 0.2], omega=[1, 2, 3], b=1, phase=0, k=1, h=1, dt=0.01)


@pytest.mark.parametrize("num, den", [([1.0, 0.0], [1.0, 0.4]), ([1.0, 0.0, 2.25], list(np.poly([-0.1, -8.8, -8.1]))),
                                      ([1.5, -0.3], [1.0, 0.0, 67.24]), ([2.0], [1.0, 0.0]), ([50.0, -200.0], [1.0, -0.01])])
def test_numpy_tustin_equals_scipy(num, den):
    from scipy import signal

    from companion.lti import bilinear, state_space

    A, B, C, D = signal.tf2ss(num, den)
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, C, D), 0.02, method="bilinear")
    ours = bilinear(*state_space(np.array(num), np.array(den)), 0.02)
    assert np.allclose(ours[0], Ad, rtol=1e-12, atol=1e-14)
    assert np.allclose(ours[1], Bd[:, 0], rtol=1e-12, atol=1e-14)
    assert np.allclose(ours[2], Cd[0], rtol=1e-12, atol=1e-14)
    assert ours[3] == pytest.approx(Dd[0, 0], rel=1e-12, abs=1e-14)
