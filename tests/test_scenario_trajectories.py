"""Piecewise-quintic references through joint samples (`hydftc.scenario.trajectories`)."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario.reference import sampled
from hydftc.scenario.trajectories import interpolated

TIMES = np.array([0.0, 1.0, 2.5, 3.0])  # [s]
POSITIONS = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5], [0.2, 0.1]])  # (4, 2) [rad]


@pytest.mark.parametrize("interpolation", ["spline", "minimum_jerk"])
def test_passes_through_the_samples_and_rests_at_both_ends(interpolation):
    ref = interpolated(TIMES, POSITIONS, interpolation, "w[{k}]")
    q, qd, qdd = sampled(ref, TIMES)
    np.testing.assert_allclose(q, POSITIONS, rtol=0, atol=1e-14)
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(qdd[[0, -1]], 0.0, atol=1e-10)
    if interpolation == "minimum_jerk":  # at rest at every sample
        np.testing.assert_allclose(qd, 0.0, atol=1e-12)


@pytest.mark.parametrize("interpolation", ["spline", "minimum_jerk"])
def test_continuous_to_the_acceleration_at_every_breakpoint(interpolation):
    ref = interpolated(TIMES, POSITIONS, interpolation, "w[{k}]")
    eps = 1e-9  # [s]: a jump of O(1) would show as O(1); continuity as O(eps * next derivative)
    for t in TIMES:
        before = np.stack(sampled(ref, [t - eps]))[:, 0]  # (3, n): q, q', q''
        after = np.stack(sampled(ref, [t + eps]))[:, 0]
        np.testing.assert_allclose(after, before, rtol=0, atol=1e-6)


def test_minimum_jerk_is_the_closed_form():
    ref = interpolated(TIMES[:2], POSITIONS[:2], "minimum_jerk", "w[{k}]")
    t = np.linspace(0.0, 1.0, 11)
    q, qd, qdd = sampled(ref, t)
    step = POSITIONS[1] - POSITIONS[0]
    shape = 10 * t**3 - 15 * t**4 + 6 * t**5
    np.testing.assert_allclose(q, POSITIONS[0] + np.outer(shape, step), atol=1e-14)
    np.testing.assert_allclose(qd, np.outer(30 * t**2 - 60 * t**3 + 30 * t**4, step),
                               atol=1e-13)
    np.testing.assert_allclose(qdd, np.outer(60 * t - 180 * t**2 + 120 * t**3, step),
                               atol=1e-12)


def test_spline_derivatives_match_finite_differences():
    ref = interpolated(TIMES, POSITIONS, "spline", "w[{k}]")
    h = 1e-6
    t = np.array([0.3, 1.7, 2.6, 2.9])
    q, qd, qdd = sampled(ref, t)
    plus, minus = sampled(ref, t + h), sampled(ref, t - h)
    np.testing.assert_allclose((plus[0] - minus[0]) / (2 * h), qd, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose((plus[1] - minus[1]) / (2 * h), qdd, rtol=1e-6, atol=1e-5)


@pytest.mark.parametrize(("times", "match"), [
    ([0.0, 1.0, 1.0, 2.0], r"^w\[2\]: time 1 s is not after the previous sample's 1 s"),
    ([0.0, 2.0, 1.0, 3.0], r"^w\[2\]: time 1 s is not after .* times must increase strictly"),
    ([0.0, np.nan, 1.0, 3.0], r"^w\[1\]: time or position is not a finite number"),
])
def test_samples_out_of_time_order_are_named(times, match):
    with pytest.raises(ConfigError, match=match):
        interpolated(np.array(times), POSITIONS, "spline", "w[{k}]")


def test_one_sample_is_not_a_trajectory():
    with pytest.raises(ConfigError, match=r"^w\[0\]: 1 sample\(s\); a reference needs at least 2"):
        interpolated(TIMES[:1], POSITIONS[:1], "spline", "w[{k}]")
