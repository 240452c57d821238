"""Scenario elements: time profiles, the reference trajectory and the matched coupling."""

import math

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario import (
    PROFILE_CODES,
    SATURATED_EXPONENT,
    SinusoidReference,
    external_force,
    matched_coupling,
    matched_disturbances,
    profile_value,
    reference_at,
    reference_position,
)


@pytest.mark.parametrize(
    ("kind", "t", "expected"),
    [
        ("none", 5.0, 0.0),
        ("step", 0.999, 0.0),
        ("step", 1.0, 2.0),
        ("step", 7.0, 2.0),
        ("ramp", 0.5, 0.0),
        ("ramp", 1.25, 1.0),  # rate 2 1/s: half of final 2 after 0.25 s
        ("ramp", 1.5, 2.0),
        ("ramp", 9.0, 2.0),
        ("exponential", 0.0, 0.0),
        ("exponential", 1.0, 0.0),
        ("exponential", 1.5, 2.0 * (1.0 - math.exp(-1.0))),
        ("exponential", 50.0, 2.0),
    ],
)
def test_profile_values(kind, t, expected):
    assert profile_value(PROFILE_CODES[kind], 1.0, 2.0, 2.0, t) == pytest.approx(
        expected, rel=1e-12, abs=1e-15
    )


def test_saturated_exponential_profile_is_exactly_final():
    final, onset, rate = 1.5e-9, 40.0, 0.5
    exponents = np.linspace(SATURATED_EXPONENT - 3.0, SATURATED_EXPONENT + 20.0, 2001)
    for x in exponents:
        t = onset + x / rate
        formula = final * (1.0 - math.exp(-rate * (t - onset)))
        assert profile_value(PROFILE_CODES["exponential"], onset, final, rate, t) == formula
    assert final * (1.0 - math.exp(-SATURATED_EXPONENT)) == final  # where the shortcut starts


def _random_reference(rng, n):
    return SinusoidReference(
        offset=rng.normal(size=n), amplitude=rng.uniform(0.1, 1.0, n),
        omega=rng.uniform(1.0, 10.0, n), phase=rng.uniform(0, 2 * np.pi, n),
    )


def test_reference_derivatives_match_finite_differences():
    rng = np.random.default_rng(3)
    n = 3
    ref = _random_reference(rng, n)
    h = 1e-5

    def at(t):
        out = np.zeros((3, n))
        reference_at(ref, t, out[0], out[1], out[2])
        return out

    for t in rng.uniform(0.0, 10.0, 20):
        mid, plus, minus = at(t), at(t + h), at(t - h)
        np.testing.assert_allclose((plus[0] - minus[0]) / (2 * h), mid[1], rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose((plus[1] - minus[1]) / (2 * h), mid[2], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(mid[0], ref.offset + ref.amplitude * np.sin(ref.omega * t
                                                                               + ref.phase))


def test_reference_position_is_reference_at_to_the_bit():
    rng = np.random.default_rng(5)
    n = 3
    ref = _random_reference(rng, n)
    full, position = np.zeros((3, n)), np.zeros(n)
    for t in rng.uniform(0.0, 100.0, 200):
        reference_at(ref, t, full[0], full[1], full[2])
        reference_position(ref, t, position)
        assert np.array_equal(position, full[0])


@pytest.mark.parametrize("interpretation", ["pressure_rate", "force_rate"])
def test_matched_coupling(interpretation):
    a1 = np.array([3.1e-4, 2.0e-4])
    a2 = np.array([1.8e-4, 0.9e-4])
    to_p1, to_p2 = matched_coupling(interpretation, a1, a2)
    f = 1.3e7
    lumped = a1 * to_p1 * f - a2 * to_p2 * f  # f_x3 = A1 w1 - A2 w2 [N/s]
    expected = (a1 - a2) * f if interpretation == "pressure_rate" else np.full(2, f)
    np.testing.assert_allclose(lumped, expected, rtol=1e-14)


def test_matched_coupling_unknown_interpretation():
    with pytest.raises(ConfigError, match="'volume_rate' is not one of pressure_rate, force_rate"):
        matched_coupling("volume_rate", np.ones(1), np.ones(1))


def test_disturbance_signals(leg, quiet_disturbances):
    dist = quiet_disturbances(
        leg,
        force=np.array([10.0, 0.0, -20.0]),
        force_kind=PROFILE_CODES["exponential"],
        force_rate=1.0,
        matched_amplitude=np.array([[3.75e7, 1.25e7], [3.75e7, 1.25e7]]),
        matched_omega=np.array([2 * np.pi / 3, 4 * np.pi / 3]),
        matched_phase=np.zeros(2),
    )
    t = 0.4
    expected_f = 3.75e7 * math.sin(2 * math.pi * t / 3) + 1.25e7 * math.sin(4 * math.pi * t / 3)
    matched = np.zeros(2)
    matched_disturbances(dist, t, np.zeros(2), matched)
    assert matched[1] == pytest.approx(expected_f, rel=1e-12)
    out = np.zeros(3)
    external_force(dist, 2.0, out)
    np.testing.assert_allclose(out, np.array([10.0, 0.0, -20.0]) * (1 - math.exp(-2.0)))

