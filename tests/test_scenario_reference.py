"""The sinusoidal reference trajectory (`hydftc.scenario.reference`)."""

import numpy as np

from hydftc.scenario.reference import SinusoidReference, reference_at, reference_position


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


def test_reference_at_known_times():
    ref = SinusoidReference(offset=np.array([0.1, -0.2]), amplitude=np.array([0.5, 0.25]),
                            omega=np.array([np.pi, 2.0]), phase=np.array([0.0, np.pi / 2]))
    q, qd, qdd = np.zeros(2), np.zeros(2), np.zeros(2)
    reference_at(ref, 0.5, q, qd, qdd)  # pi t = pi / 2; 2 t + pi / 2 = 1 + pi / 2
    np.testing.assert_allclose(q, [0.6, -0.2 + 0.25 * np.cos(1.0)], rtol=1e-14)
    np.testing.assert_allclose(qd, [0.0, -0.5 * np.sin(1.0)], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(qdd, [-0.5 * np.pi**2, -np.cos(1.0)], rtol=1e-14)
