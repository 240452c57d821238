"""Valve flows, orifice roots, leakage and chamber compressibility: eqs. (5)-(9)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydftc.actuators import (
    chamber_volumes,
    leakage_flow,
    pressure_rates,
    signed_root,
    smooth_friction,
    smooth_sign,
    valve_flows,
)

# HyQ-like valve and supply (robots/hyq_leg.urdf).
KQKU = 4.65e-4 * 3e-6  # k_q k_u [m^3/(s V sqrt(Pa))]
PS = 16e6  # supply [Pa]
PR = 3e5  # return [Pa]
DPT = 1e4  # orifice transition [Pa]
BETA = 1.25e9  # bulk modulus [Pa]
A1, A2 = 3.14e-4, 1.77e-4  # piston areas [m^2]
V01, V02 = 1.5e-5, 1.0e-5  # mid-stroke volumes [m^3]


def plain_root(dp):
    return math.copysign(math.sqrt(abs(dp)), dp)


@pytest.mark.parametrize("seed", range(3))
def test_valve_flows_match_orifice_equation_both_directions(seed):
    rng = np.random.default_rng(seed)
    checked = 0
    for _ in range(200):
        u = rng.uniform(-12.0, 12.0)
        p1, p2 = rng.uniform(PR, PS, size=2)
        q1, q2 = valve_flows(u, p1, p2, KQKU, PS, PR, DPT)
        if u >= 0.0:  # supply -> chamber 1, chamber 2 -> return
            drop1, drop2 = PS - p1, p2 - PR
        else:  # chamber 1 -> return, supply -> chamber 2
            drop1, drop2 = p1 - PR, PS - p2
        if min(drop1, drop2) <= 100 * DPT:
            continue
        checked += 1
        assert q1 == pytest.approx(KQKU * u * math.sqrt(drop1), rel=1e-4)
        assert q2 == pytest.approx(KQKU * u * math.sqrt(drop2), rel=1e-4)
        # Direction: u > 0 fills chamber 1 (q1 > 0) and drains chamber 2 (q2 > 0 is outflow).
        assert np.sign(q1) == np.sign(u) and np.sign(q2) == np.sign(u)
    assert checked > 100


def test_valve_closed_gives_no_flow():
    assert valve_flows(0.0, 5e6, 7e6, KQKU, PS, PR, DPT) == (0.0, 0.0)


def test_signed_root_odd_monotone_and_limits():
    dp = np.concatenate([-np.logspace(-2, 8, 400)[::-1], [0.0], np.logspace(-2, 8, 400)])
    r = np.array([signed_root(x, DPT) for x in dp])
    # odd
    r_neg = np.array([signed_root(-x, DPT) for x in dp])
    np.testing.assert_allclose(r_neg, -r, rtol=0, atol=1e-15)
    # strictly monotone
    assert np.all(np.diff(r) > 0)
    # sign(dp) sqrt|dp| away from zero (2.5e-5 relative beyond 100 dp_t)
    far = np.abs(dp) > 100 * DPT
    exact = np.sign(dp[far]) * np.sqrt(np.abs(dp[far]))
    np.testing.assert_allclose(r[far], exact, rtol=2.6e-5)
    # laminar near zero: slope 1/sqrt(dp_t)
    near = np.abs(dp) < 1e-3 * DPT
    np.testing.assert_allclose(r[near], dp[near] / math.sqrt(DPT), rtol=1e-6, atol=1e-300)


@pytest.mark.parametrize("seed", range(2))
def test_leakage_flows_from_high_to_low_pressure(seed):
    rng = np.random.default_rng(seed)
    c0, ct = 1e-15, 1e-9
    for _ in range(100):
        p1, p2 = rng.uniform(PR, PS, size=2)
        q = leakage_flow(p1, p2, c0, ct, DPT)
        dp = p1 - p2
        assert np.sign(q) == np.sign(dp)
        if abs(dp) > 100 * DPT:
            assert q == pytest.approx(c0 * dp + ct * plain_root(dp), rel=3e-5)
    assert leakage_flow(5e6, 5e6, c0, ct, DPT) == 0.0


def test_chamber_volumes_follow_piston():
    v1, v2 = chamber_volumes(0.3 + 0.01, 0.3, A1, A2, V01, V02)
    assert v1 == pytest.approx(V01 + A1 * 0.01, rel=1e-14)
    assert v2 == pytest.approx(V02 - A2 * 0.01, rel=1e-14)


def test_signed_root_is_pow_within_an_ulp():
    """Two square roots in place of pow(., 0.25): at most one ulp from pow's value."""
    dp = np.random.default_rng(3).uniform(-3e7, 3e7, 20000)
    for x in dp:
        exact = x / (x * x + DPT * DPT) ** 0.25
        assert abs(signed_root(x, DPT) - exact) <= np.spacing(abs(exact))


def test_smooth_sign_is_tanh_within_its_absolute_error():
    """tanh from one exponential: 2.3e-16 absolute everywhere, odd, +-1 at +-inf, no overflow."""
    z = np.concatenate([np.linspace(-40.0, 40.0, 40001), np.logspace(-30, 3, 400),
                        -np.logspace(-30, 3, 400), [1e308, -1e308]])
    with np.errstate(all="raise"):
        values = np.array([smooth_sign.py_func(x) for x in z])
    assert np.max(np.abs(values - np.tanh(z))) <= 2.3e-16
    assert np.array_equal(values, -np.array([smooth_sign.py_func(-x) for x in z]))
    assert smooth_sign(np.inf) == 1.0 and smooth_sign(-np.inf) == -1.0 and smooth_sign(0.0) == 0.0


def test_smooth_friction():
    assert smooth_friction(0.0, 40.0, 3.0, 1.0) == 0.0
    assert smooth_friction(2.0, 40.0, 3.0, 0.5) == pytest.approx(80.0 + 3.0 * math.tanh(4.0))
    assert smooth_friction(-2.0, 40.0, 3.0, 0.5) == -smooth_friction(2.0, 40.0, 3.0, 0.5)


def test_closed_valve_compressibility_closed_form():
    """u = 0, no leakage, imposed c(t): P(t) = P0 - beta ln(V(t) / V0) in each chamber."""
    mid = 0.3
    amp, omega = 2e-4, 2 * np.pi * 2.0  # piston motion c(t) = mid + amp sin(omega t) [m]
    p0 = np.array([6e6, 9e6])

    def c_of(t):
        return mid + amp * np.sin(omega * t), amp * omega * np.cos(omega * t)

    def rhs(t, p):
        c, c_dot = c_of(t)
        v1, v2 = chamber_volumes(c, mid, A1, A2, V01, V02)
        q1, q2 = valve_flows(0.0, p[0], p[1], KQKU, PS, PR, DPT)
        q_leak = leakage_flow(p[0], p[1], 0.0, 0.0, DPT)
        return pressure_rates(c_dot, v1, v2, q1, q2, q_leak, A1, A2, BETA)

    t_end = 1.0
    t_eval = np.linspace(0.0, t_end, 201)
    sol = solve_ivp(rhs, (0.0, t_end), p0, method="DOP853", t_eval=t_eval, rtol=1e-12,
                    atol=1e-6)
    assert sol.success
    c, _ = c_of(t_eval)
    v1, v2 = chamber_volumes(c, mid, A1, A2, V01, V02)
    exact1 = p0[0] - BETA * np.log(v1 / V01)
    exact2 = p0[1] - BETA * np.log(v2 / V02)
    # Both chambers swing by several MPa; the closed form holds to 1e-8 relative.
    assert np.ptp(exact1) > 1e6 and np.ptp(exact2) > 1e6
    residual = max(np.max(np.abs(sol.y[0] - exact1) / np.abs(exact1)),
                   np.max(np.abs(sol.y[1] - exact2) / np.abs(exact2)))
    assert np.all(exact1 > PR) and np.all(exact2 > PR)
    print(f"compressibility residual {residual:.3g}")
    assert residual < 1e-8, residual
