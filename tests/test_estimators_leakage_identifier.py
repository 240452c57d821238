"""Leakage identifier (22)-(24): exact decay, excitation, activation and projection."""

import math

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.estimators.leakage_identifier import (
    identifier_state,
    identifier_step,
    make_identifier,
)

T = 2e-4  # controller period [s]
GAMMA = 1e-28  # paper's gain [m^6/(N^2 Pa s)]
F3_SCALE = 1.2e14  # f3 magnitude along the reference trajectory [N sqrt(Pa)/m^3]
C_TRUE = 1.0e-9  # true leakage coefficient [m^3/(s sqrt(Pa))]


def regressor(t):
    """f3-like excitation: scale * sqrt|sin| * sgn(sin) at the reference frequency."""
    s = np.sin(2 * np.pi * t / 1.5)
    return F3_SCALE * np.sqrt(np.abs(s)) * np.sign(s)


def run(params, t, c_true, disturbance=None, active=None, c0=0.0):
    m = params.gamma.shape[0]
    c_hat = identifier_state(params, c0)
    active = np.ones(m) if active is None else active
    out = np.empty((t.size, m))
    for n, tn in enumerate(t):
        out[n] = c_hat
        f3 = np.full(m, regressor(tn))
        b = np.full(m, 1e5 * math.sin(tn))  # nominal force rate [N/s]
        f = 0.0 if disturbance is None else disturbance(tn)
        z = b - f3 * c_true + f  # eq. (22)
        identifier_step(params, c_hat, f3, z, b, active)
    return out


def test_converges_at_the_rate_gamma_f3_squared_predicts():
    params = make_identifier(GAMMA, T)
    t = np.arange(0.0, 8.0, T)
    est = run(params, t, C_TRUE)[:, 0]
    rate = GAMMA * regressor(t) ** 2  # a(t) [1/s]
    predicted = C_TRUE * np.exp(-np.concatenate([[0.0], np.cumsum(rate[:-1]) * T]))
    np.testing.assert_allclose(C_TRUE - est, predicted, rtol=1e-9, atol=1e-24)
    tau = 1.0 / np.mean(rate)  # ~1.1 s
    i_tau = np.searchsorted(t, tau)
    assert 0.25 < (C_TRUE - est[i_tau]) / C_TRUE < 0.5  # ~ e^-1 after one predicted time constant
    assert abs(est[-1] - C_TRUE) < 0.01 * C_TRUE  # 7 time constants


def test_bounded_bias_under_matched_disturbance():
    params = make_identifier(GAMMA, T)
    t = np.arange(0.0, 10.0, T)
    est = run(params, t, C_TRUE, disturbance=lambda tn: 3e3 * math.sin(3.0 * tn))[:, 0]
    # bias ~ |f| / |f3| = 3e3 / 1.2e14 = 2.5e-11, i.e. 2.5 % of C_true
    assert np.max(np.abs(est[t > 6.0] - C_TRUE)) < 0.1 * C_TRUE


def test_holds_without_excitation_and_when_inactive():
    params = make_identifier([GAMMA, GAMMA], T)
    c_hat = identifier_state(params, [3e-10, 4e-10])
    for _ in range(1000):
        identifier_step(
            params,
            c_hat,
            np.array([0.0, F3_SCALE]),
            np.array([5e4, 5e4]),
            np.zeros(2),
            np.array([1.0, 0.0]),
        )
    np.testing.assert_array_equal(c_hat, [3e-10, 4e-10])


def test_small_regressor_series_is_continuous():
    params = make_identifier(GAMMA, T)
    f3_edge = math.sqrt(1e-5 / (GAMMA * T))  # where the series branch hands over to expm1
    results = []
    for f3 in (f3_edge * (1 - 1e-9), f3_edge * (1 + 1e-9)):
        c_hat = np.array([1e-9])
        identifier_step(
            params, c_hat, np.array([f3]), np.array([-f3 * 2e-9]), np.zeros(1), np.ones(1)
        )
        results.append(c_hat[0])
    assert abs(results[0] - results[1]) < 1e-12 * 1e-9 + 1e-9 * 1e-8


def test_projection_bounds():
    t = np.arange(0.0, 4.0, T)
    est = run(make_identifier(GAMMA, T), t, -C_TRUE)  # non-physical negative "leakage"
    assert np.all(est >= 0.0) and est[-1, 0] == 0.0
    est = run(make_identifier(GAMMA, T, c_min=0.0, c_max=0.5 * C_TRUE), t, C_TRUE)
    assert np.all(est <= 0.5 * C_TRUE) and est[-1, 0] == 0.5 * C_TRUE
    np.testing.assert_array_equal(identifier_state(make_identifier(GAMMA, T), -1.0), [0.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"gamma": 0.0, "period": T}, r"gamma\[0\] = 0.0"),
        ({"gamma": [1e-28, -1e-28], "period": T}, r"gamma\[1\] = -1e-28"),
        ({"gamma": [[1e-28]], "period": T}, "1-D array"),
        ({"gamma": 1e-28, "period": 0.0}, r"period = 0.0 \[s\]"),
        ({"gamma": 1e-28, "period": T, "c_min": 1.0, "c_max": 0.0}, "need c_min <= c_max"),
        (
            {"gamma": [1e-28, 1e-28], "period": T, "c_min": [0, 0, 0]},
            r"expected a scalar or \(2,\)",
        ),
        ({"gamma": 1e-28, "period": T, "c_max": float("nan")}, "NaN"),
    ],
)
def test_factory_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        make_identifier(**kwargs)


def test_shape_mismatch_is_caught_in_the_kernel():
    params = make_identifier([GAMMA, GAMMA], T)
    with pytest.raises(ConfigError, match="channel count"):
        identifier_step(params, np.zeros(2), np.zeros(1), np.zeros(2), np.zeros(2), np.ones(2))
