"""The compiled reference trajectory (`hydftc.scenario.reference`)."""

import numpy as np
import pytest

from hydftc.compiler.jit import compiled
from hydftc.scenario.reference import (
    end_time,
    piecewise,
    reference_at,
    reference_position,
    sampled,
    sinusoid,
)


def _random_reference(rng, n):
    return sinusoid(
        offset=rng.normal(size=n), amplitude=rng.uniform(0.1, 1.0, n),
        omega=rng.uniform(1.0, 10.0, n), phase=rng.uniform(0, 2 * np.pi, n),
    )


def _random_polynomial(rng, n, segments=4):
    breaks = np.concatenate([[0.5], 0.5 + np.cumsum(rng.uniform(0.2, 1.0, segments))])
    return piecewise(breaks, rng.normal(size=(segments, 6, n)))


@compiled
def _sinusoid_of_before(offset, amplitude, omega, phase, t, qd, qd_dot, qd_ddot):
    # The sinusoid's law as it was before the polynomial (0.2.0): the same operations.
    for i in range(offset.shape[0]):
        angle = omega[i] * t + phase[i]
        s = np.sin(angle)
        c = np.cos(angle)
        qd[i] = offset[i] + amplitude[i] * s
        qd_dot[i] = amplitude[i] * omega[i] * c
        qd_ddot[i] = -amplitude[i] * omega[i] ** 2 * s


def test_a_sinusoid_is_the_law_of_before_to_the_bit():
    rng = np.random.default_rng(11)
    n = 3
    args = (rng.normal(size=n), rng.uniform(0.1, 1.0, n), rng.uniform(1.0, 10.0, n),
            rng.uniform(0, 2 * np.pi, n))
    ref = sinusoid(*args)
    new, old = np.zeros((3, n)), np.zeros((3, n))
    for t in rng.uniform(0.0, 100.0, 200):
        reference_at(ref, t, *new)
        _sinusoid_of_before(*args, t, *old)
        assert np.array_equal(new, old)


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
        amplitude, omega, phase = (v[:, 0] for v in (ref.amplitude, ref.omega, ref.phase))
        np.testing.assert_allclose(mid[0], ref.offset + amplitude * np.sin(omega * t + phase))


def test_polynomial_and_its_derivatives_against_numpy_and_finite_differences():
    rng = np.random.default_rng(7)
    n = 2
    ref = _random_polynomial(rng, n)
    h = 1e-6
    for s in range(ref.coefficients.shape[0]):
        t0, t1 = ref.breaks[s], ref.breaks[s + 1]
        for t in rng.uniform(t0 + 2 * h, t1 - 2 * h, 5):
            q, qd, qdd = (row[0] for row in sampled(ref, [t]))
            tau = t - t0
            for i in range(n):
                poly = np.polynomial.Polynomial(ref.coefficients[s, :, i])
                np.testing.assert_allclose(
                    [q[i], qd[i], qdd[i]], [poly(tau), poly.deriv()(tau), poly.deriv(2)(tau)],
                    rtol=1e-12, atol=1e-12)
            plus, minus = sampled(ref, [t + h])[:2], sampled(ref, [t - h])[:2]
            np.testing.assert_allclose((plus[0][0] - minus[0][0]) / (2 * h), qd, rtol=1e-6,
                                       atol=1e-6)
            np.testing.assert_allclose((plus[1][0] - minus[1][0]) / (2 * h), qdd, rtol=1e-6,
                                       atol=1e-5)


def test_the_polynomial_is_held_at_its_ends_with_zero_derivatives():
    rng = np.random.default_rng(8)
    ref = _random_polynomial(rng, 2)
    end = end_time(ref)
    q, qd, qdd = sampled(ref, [ref.breaks[0] - 1.0, end, end + 5.0])
    np.testing.assert_array_equal(q[0], ref.coefficients[0, 0])  # before: the first value
    last = np.polynomial.polynomial.polyval(ref.breaks[-1] - ref.breaks[-2],
                                            ref.coefficients[-1])
    np.testing.assert_allclose(q[1], last, rtol=1e-12)
    np.testing.assert_array_equal(q[2], q[1])
    assert not qd[[0, 2]].any() and not qdd[[0, 2]].any()


@pytest.mark.parametrize("kind", ["sinusoid", "polynomial", "both"])
def test_reference_position_is_reference_at_to_the_bit(kind):
    rng = np.random.default_rng(5)
    n = 3
    sine, poly = _random_reference(rng, n), _random_polynomial(rng, n)
    ref = {"sinusoid": sine, "polynomial": poly,
           "both": sine._replace(breaks=poly.breaks, coefficients=poly.coefficients)}[kind]
    full, position = np.zeros((3, n)), np.zeros(n)
    for t in np.concatenate([rng.uniform(0.0, 10.0, 200), ref.breaks]):
        reference_at(ref, t, full[0], full[1], full[2])
        reference_position(ref, t, position)
        assert np.array_equal(position, full[0])


def test_reference_at_known_times():
    ref = sinusoid(offset=np.array([0.1, -0.2]), amplitude=np.array([0.5, 0.25]),
                   omega=np.array([np.pi, 2.0]), phase=np.array([0.0, np.pi / 2]))
    q, qd, qdd = np.zeros(2), np.zeros(2), np.zeros(2)
    reference_at(ref, 0.5, q, qd, qdd)  # pi t = pi / 2; 2 t + pi / 2 = 1 + pi / 2
    np.testing.assert_allclose(q, [0.6, -0.2 + 0.25 * np.cos(1.0)], rtol=1e-14)
    np.testing.assert_allclose(qd, [0.0, -0.5 * np.sin(1.0)], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(qdd, [-0.5 * np.pi**2, -np.cos(1.0)], rtol=1e-14)

