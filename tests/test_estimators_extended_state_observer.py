"""Extended-state observers: exact ZOH discretization and disturbance recovery."""

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from hydftc.core.errors import ConfigError
from hydftc.estimators.extended_state_observer import (
    continuous_matrices,
    eso_state,
    eso_step,
    make_eso,
    make_matched_observer,
    make_mismatched_observer,
)

T = 2e-4  # controller period [s]


def one_minus_g(w, omega, r):
    """|1 - w^r / (j omega + w)^r|: tracking-error gain of the extended state at omega."""
    return abs(1.0 - w**r / (1j * omega + w) ** r)


@pytest.mark.parametrize("order", [2, 3, 4])
def test_ad_bd_match_expm_and_integral(order):
    w = np.array([150.0, 40.0])
    params = make_eso(order, w, T)
    for i in range(2):
        f, b, gain = continuous_matrices(order, w[i])
        np.testing.assert_allclose(params.Ad[i], scipy.linalg.expm(f * T), rtol=1e-10, atol=1e-12)
        # Bd = F^-1 (Ad - I) [B, L] for invertible F (all eigenvalues at -w)
        bd = np.linalg.solve(f, (params.Ad[i] - np.eye(order)) @ np.column_stack([b, gain]))
        np.testing.assert_allclose(params.Bd[i], bd, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("order", [2, 3])
def test_gains_and_discrete_poles(order):
    w = 150.0
    f, _, gain = continuous_matrices(order, w)
    expected = [2 * w, w**2] if order == 2 else [3 * w, 3 * w**2, w**3]
    np.testing.assert_allclose(gain, expected)
    ad = make_eso(order, w, T).Ad[0]
    # characteristic polynomial of Ad is (z - exp(-w T))^r (robust check for a repeated pole)
    lam = math.exp(-w * T)
    np.testing.assert_allclose(np.poly(ad), np.poly([lam] * order), rtol=0, atol=1e-12)


def test_step_equals_continuous_observer_with_held_inputs():
    rng = np.random.default_rng(7)
    params = make_eso(3, [150.0], T)
    state = rng.normal(size=(1, 3))
    b_known, y = rng.normal(size=1), rng.normal(size=1)
    f, b, gain = continuous_matrices(3, 150.0)
    sol = scipy.integrate.solve_ivp(
        lambda t, x: f @ x + b * b_known[0] + gain * y[0],
        (0.0, T),
        state[0],
        rtol=1e-12,
        atol=1e-14,
    )
    eso_step(params, state, b_known, y)
    np.testing.assert_allclose(state[0], sol.y[:, -1], rtol=1e-9, atol=1e-12)


def test_mismatched_observer_tracks_sinusoid_plus_step():
    """Double integrator x1' = x2, x2' = b + d, d = 2 sin(3t) + 1.5 H(t - 1), b = cos(5t)."""
    w = 150.0
    params = make_mismatched_observer(w, T)
    t = np.arange(0.0, 2.0, T)
    step = np.where(t >= 1.0, 1.0, 0.0)
    tau = np.maximum(t - 1.0, 0.0)
    b = np.cos(5 * t)
    d = 2 * np.sin(3 * t) + 1.5 * step
    x2 = np.sin(5 * t) / 5 + (2 / 3) * (1 - np.cos(3 * t)) + 1.5 * tau  # x2(0) = 0
    x1 = (1 - np.cos(5 * t)) / 25 + (2 / 3) * (t - np.sin(3 * t) / 3) + 0.75 * tau**2
    state = eso_state(params, x1[0])
    est = np.empty((t.size, 3))
    for n in range(t.size - 1):
        eso_step(params, state, b[n : n + 1], x1[n : n + 1])
        est[n + 1] = state[0]
    # sinusoid lag |1 - G(j3)| * 2 = 0.12 plus held-input effects; measured 0.13
    tol = 1.5 * 2.0 * one_minus_g(w, 3.0, 3) + 1e-3
    healthy = (t > 0.3) & (t < 1.0)
    after_step = t > 1.2
    for window in (healthy, after_step):
        assert np.max(np.abs(est[window, 2] - d[window])) <= tol
        assert np.max(np.abs(est[window, 1] - x2[window])) <= tol / w * 3


def test_matched_observer_recovers_x5():
    """x3' = b + x5 [N/s] with x5 = 1e4 sin(pi t) - 5e3, b = 2e5 cos(2 pi t)."""
    w = 100.0
    params = make_matched_observer(w, T)
    t = np.arange(0.0, 2.0, T)
    b = 2e5 * np.cos(2 * np.pi * t)
    x5 = 1e4 * np.sin(np.pi * t) - 5e3
    x3 = 2e5 * np.sin(2 * np.pi * t) / (2 * np.pi) + 1e4 * (1 - np.cos(np.pi * t)) / np.pi - 5e3 * t
    state = eso_state(params, x3[0])
    est = np.empty(t.size)
    for n in range(t.size - 1):
        eso_step(params, state, b[n : n + 1], x3[n : n + 1])
        est[n + 1] = state[0, 1]
    settled = t > 0.3
    # lag |1 - G(j pi)| * 1e4 = 628 N/s plus b held over T (251 N/s); measured 637 N/s
    tol = 1.5 * 1e4 * one_minus_g(w, np.pi, 2) + 2e5 * 2 * np.pi * T
    assert np.max(np.abs(est[settled] - x5[settled])) <= tol


def test_state_layout():
    params = make_eso(3, [10.0, 20.0], T)
    state = eso_state(params, [0.1, -0.2])
    assert state.shape == (2, 3)
    np.testing.assert_array_equal(state[:, 0], [0.1, -0.2])
    assert params.Bd.shape == (2, 3, 2)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((3, 0.0, T), r"bandwidth\[0\] = 0.0 \[1/s\]"),
        ((3, [150.0, -1.0], T), r"bandwidth\[1\] = -1.0"),
        ((3, [[1.0]], T), "1-D array"),
        ((3, 150.0, 0.0), r"period = 0.0 \[s\]"),
        ((3, 150.0, -1e-3), "period = -0.001"),
        ((3, 150.0, "fast"), "not a number"),
        ((1, 150.0, T), "order = 1"),
    ],
)
def test_factory_errors(args, match):
    with pytest.raises(ConfigError, match=match):
        make_eso(*args)


def test_shape_mismatch_is_caught_in_the_kernel():
    params = make_eso(3, [1.0, 1.0], T)
    with pytest.raises(ConfigError, match="do not match"):
        eso_step(params, np.zeros((2, 2)), np.zeros(2), np.zeros(2))
