"""Levant differentiator: accuracy asymptotics on sinusoids, polynomials and noise."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.estimators.levant import levant_state, levant_step, make_levant, root_power

T = 2e-4  # controller period [s]
W = 2.0 * np.pi  # test frequency [rad/s]
TIME = np.arange(0.0, 3.0, T)
SETTLED = TIME > 1.0  # after the finite-time transient


def run(params, samples):
    """Feed samples (n,) one per period; return estimates (n, k+1) valid at each sample time."""
    state = levant_state(params, samples[0])
    buf = np.zeros(1)
    est = np.empty((samples.size, params.order + 1))
    for n, value in enumerate(samples):
        est[n] = state[:, 0]  # estimate at t_n from samples up to t_(n-1): a one-step predictor
        buf[0] = value
        levant_step(params, state, buf, T)
    return est


def max_err(est, truth):
    return np.max(np.abs(est[SETTLED] - truth[SETTLED]))


def sine():
    return np.sin(W * TIME), W * np.cos(W * TIME), -(W**2) * np.sin(W * TIME)


def test_first_order_on_sine_error_is_order_L_T():
    f, d1, _ = sine()
    lip = 2.0 * W**2  # >= |f''| with margin
    est = run(make_levant(1, lip), f)
    assert max_err(est[:, 1], d1) <= 4.0 * lip * T  # measured 2.9 L T


def test_second_order_on_sine_error_is_order_L_T2():
    f, d1, d2 = sine()
    lip = 2.0 * W**3  # >= |f'''| with margin
    est = run(make_levant(2, lip), f)
    assert max_err(est[:, 1], d1) <= 6.0 * lip * T**2  # measured 3.4 L T^2
    assert max_err(est[:, 2], d2) <= 6.0 * lip * T  # measured 3.2 L T


def test_second_order_beats_first_order_at_same_period():
    f, d1, _ = sine()
    e1 = max_err(run(make_levant(1, 2.0 * W**2), f)[:, 1], d1)
    e2 = max_err(run(make_levant(2, 2.0 * W**3), f)[:, 1], d1)
    assert e2 < e1 / 100.0


def test_taylor_terms_beat_plain_euler_for_order_two():
    f, d1, _ = sine()
    lip = 2.0 * W**3
    e_taylor = max_err(run(make_levant(2, lip, taylor=True), f)[:, 1], d1)
    e_euler = max_err(run(make_levant(2, lip, taylor=False), f)[:, 1], d1)
    assert e_taylor < e_euler / 20.0  # measured ~90x


def test_polynomials():
    f1 = 0.5 * TIME**2 - TIME  # f'' = 1
    est = run(make_levant(1, 2.0), f1)
    assert max_err(est[:, 1], TIME - 1.0) <= 4.0 * 2.0 * T
    f2 = TIME**3 / 6.0 - TIME  # f''' = 1
    lip = 20.0
    est = run(make_levant(2, lip), f2)
    assert max_err(est[:, 1], 0.5 * TIME**2 - 1.0) <= 4.0 * lip * T**2
    assert max_err(est[:, 2], TIME) <= 4.0 * lip * T


@pytest.mark.parametrize("order", [1, 2])
def test_bounded_noise_gives_bounded_error(order):
    eps = 1e-4  # uniform noise bound [unit of f]
    rng = np.random.default_rng(1234)
    f, d1, _ = sine()
    noisy = f + rng.uniform(-eps, eps, f.shape)
    lip = 2.0 * W ** (order + 1)
    est = run(make_levant(order, lip), noisy)
    bound = 4.0 * lip ** (1.0 / (order + 1)) * eps ** (order / (order + 1.0))
    assert max_err(est[:, 1], d1) <= bound  # measured 1.5 (k=1), 1.8 (k=2) of the scale


def test_channels_are_independent_and_substeps_run():
    params = make_levant(2, [20.0, 2.0 * W**3], substeps=3)
    state = levant_state(params, [5.0, 0.0])
    for n in range(2000):
        levant_step(params, state, np.array([5.0, 0.0]), T)
    np.testing.assert_allclose(state[:, 0], [5.0, 0.0, 0.0], atol=1e-9)
    assert state.shape == (3, 2)


def test_default_gains_are_levant_2003():
    np.testing.assert_array_equal(make_levant(1, 1.0).gains, [1.5, 1.1])
    np.testing.assert_array_equal(make_levant(2, 1.0).gains, [3.0, 1.5, 1.1])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"order": 0, "lipschitz": 1.0}, "order = 0"),
        ({"order": 7, "lipschitz": 1.0}, "order = 7"),
        ({"order": 1, "lipschitz": 0.0}, r"lipschitz\[0\] = 0.0"),
        ({"order": 1, "lipschitz": [1.0, -2.0]}, r"lipschitz\[1\] = -2.0"),
        ({"order": 1, "lipschitz": np.ones((2, 2))}, "1-D array"),
        ({"order": 1, "lipschitz": 1.0, "substeps": 0}, "substeps = 0"),
        ({"order": 2, "lipschitz": 1.0, "gains": [1.0, 1.0]}, r"expected \(3,\)"),
        ({"order": 1, "lipschitz": 1.0, "gains": [1.0, 0.0]}, r"gains\[1\] = 0.0"),
    ],
)
def test_factory_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        make_levant(**kwargs)


def test_shape_mismatch_is_caught_in_the_kernel():
    params = make_levant(2, [1.0, 1.0])
    with pytest.raises(ConfigError, match="do not match"):
        levant_step(params, np.zeros((2, 2)), np.zeros(2), T)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_root_power_is_pow_within_a_few_ulps(order):
    """Square and cube roots for the exponents of k <= 2, pow beyond: 16 ulps at most (2e-15)."""
    x = np.random.default_rng(order).uniform(0.0, 1e6, 5000)
    for p in make_levant(order, [1.0]).exponents:
        exact = x**p
        got = np.array([root_power(v, p) for v in x])
        assert np.all(np.abs(got - exact) <= 16 * np.spacing(exact))
