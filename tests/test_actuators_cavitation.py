"""Cavitation: the effective bulk modulus with entrained air and the vapour-pressure floor."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from hydftc.actuators import REFERENCE_PRESSURE, cavitating_pressure_rate, effective_bulk_modulus
from hydftc.actuators.cavitation import CAVITATION_BAND, VAPOUR_PRESSURE

BETA = 1.25e9  # oil bulk modulus [Pa] (robots/hyq_leg.urdf)
PV, BAND = VAPOUR_PRESSURE, CAVITATION_BAND  # floor [Pa], its transition width [Pa]
V0 = 1.5e-5  # chamber volume [m^3]
A1 = 3.14e-4  # piston area [m^2]


def beta(p, air=0.0, net_flow=-1e-6):
    """The effective bulk modulus [Pa] of a chamber being emptied (or filled: net_flow > 0)."""
    return effective_bulk_modulus(p, net_flow, BETA, PV, BAND, air)


def rate(p, net_flow, volume=V0, air=0.0):
    return cavitating_pressure_rate(p, net_flow, volume, BETA, PV, BAND, air)


def test_without_air_above_the_band_it_is_the_oil_bulk_modulus_bit_for_bit():
    for p in np.linspace(PV + BAND, 40e6, 97):
        assert beta(p) == BETA and beta(p, net_flow=1e-6) == BETA  # exact: today's physics
        assert rate(p, -3e-5) == BETA / V0 * -3e-5


def test_floor_factor_falls_to_zero_at_the_vapour_pressure():
    assert beta(PV) == 0.0 and beta(PV - 1e4) == 0.0 and beta(-1e6) == 0.0
    # linear at the floor, slope 2 / band (the factor s (2 - s)), continuous at the band's top
    small = 1e-3 * BAND
    assert beta(PV + small) == pytest.approx(BETA * small / BAND * (2.0 - small / BAND), rel=1e-12)
    assert beta(PV + BAND * (1.0 - 1e-9)) == pytest.approx(BETA, rel=1e-12)
    values = [beta(p) for p in np.linspace(PV, PV + 2 * BAND, 201)]
    assert np.all(np.diff(values) >= 0.0)
    # filling: the void collapses at once, the oil recompresses at full stiffness
    assert beta(PV, net_flow=1e-9) == BETA and beta(PV - 1e4, net_flow=1e-9) == BETA


@pytest.mark.parametrize("air", [1e-4, 1e-3, 1e-2])
def test_air_fraction_model_is_the_mixture_of_oil_and_isothermal_air(air):
    """beta = -V dp/dV of a unit of oil (compliance 1 / beta_l) plus air at p V_g = alpha p0."""
    for p in np.geomspace(PV + BAND, 30e6, 25):
        gas = air * REFERENCE_PRESSURE / p  # air volume per unit oil volume [-]
        compliance = 1.0 / BETA + gas / p  # -dV/dp per unit oil volume [1/Pa]
        assert beta(p, air) == pytest.approx((1.0 + gas) / compliance, rel=1e-13)
    # more air, softer oil; at high pressure the air is compressed away and beta -> beta_l
    assert beta(1e6, air) < beta(1e6, air / 10.0) < BETA
    assert beta(30e6, air) / BETA > beta(1e6, air) / BETA


@pytest.mark.parametrize("air", [0.0, 1e-3])
def test_sealed_chamber_conserves_its_oil_mass(air):
    """A closed chamber squeezed from V0 to V1: int_p0^p1 dp / beta(p) = ln(V0 / V1).

    Oil mass rho V with d rho / rho = dp / beta: the pressure state of eq. (6) conserves it
    when the flows are zero (valve closed, no leakage).
    """
    speed = 0.05  # piston speed [m/s]; 20 ms move by 1 mm
    duration = 0.02

    def squeezed(t, y):  # the piston retracts: net flow -A1 c_dot > 0 into chamber 1
        return [rate(y[0], A1 * speed, V0 - A1 * speed * t, air)]

    p0 = 2e6
    sol = solve_ivp(squeezed, (0.0, duration), [p0], rtol=1e-11, atol=1e-3)
    p1 = sol.y[0, -1]
    v1 = V0 - A1 * speed * duration
    integral = quad(lambda p: 1.0 / beta(p, air), p0, p1, epsabs=0.0, epsrel=1e-12)[0]
    assert integral == pytest.approx(math.log(V0 / v1), rel=1e-7)
    if air == 0.0:
        assert p1 == pytest.approx(p0 + BETA * math.log(V0 / v1), rel=1e-8)


def _rk4(rate, y, h, steps):
    out = [y]
    for k in range(steps):
        t = k * h
        k1 = rate(t, y)
        k2 = rate(t + h / 2, y + h / 2 * k1)
        k3 = rate(t + h / 2, y + h / 2 * k2)
        k4 = rate(t + h, y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y)
    return np.array(out)


@pytest.mark.parametrize("speed", [1e-4, 1e-3, 1e-2])
def test_chamber_emptied_against_vacuum_settles_at_the_floor(speed):
    """A sealed chamber whose piston pulls out: without cavitation its pressure would fall to
    p0 - beta ln(V1 / V0) (hundreds of MPa below zero); with it, it settles on the floor from
    above, at the plant's RK4 step, and rises again as soon as the piston comes back. Where one
    step's fall h beta A1 c_dot / V exceeds the floor's band, a step may overshoot below the
    floor (A152); it stays inside the physical range and returns to the floor.
    """
    h, pull = 2e-4, 0.4  # the paper's plant step [s]; pulled for 0.4 s, then pushed back

    def pulled_out(t, y):
        sign = 1.0 if t < pull else -1.0  # pull out (chamber 1 grows), then push back in
        volume = V0 + A1 * speed * (t if t < pull else 2 * pull - t)
        return np.array([rate(y[0], -A1 * speed * sign, volume)])

    p = _rk4(pulled_out, np.array([3e5]), h, int(1.1 * pull / h))[:, 0]
    pulled = p[: int(pull / h)]  # up to the last step before the push
    assert np.all(pulled >= PV - BAND)  # inside the physical range (`plant.checks`)
    assert abs(pulled[-1] - PV) < 1e-3 * BAND and abs(pulled[-10] - PV) < 1e-3 * BAND  # settled
    if speed <= 1e-4:  # one step's fall well inside the band: from above, monotone
        assert np.all(pulled >= PV) and np.all(np.diff(pulled) <= 0.0)
    assert p[-1] > PV + BAND  # pushed back: the pressure rises off the floor
