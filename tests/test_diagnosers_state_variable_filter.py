"""The causal state-variable filter (hydftc.diagnosers.state_variable_filter)."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.diagnosers.state_variable_filter import derivatives, make_filter, sample_period

PERIOD = 2e-4  # [s]


def test_derivatives_of_a_sinusoid_match_the_analytic_ones_delayed():
    """H = w^3/(s + w)^3 at 25 Hz on a 1.5 s sine: gain |H(jW)|, delay 3 atan(W/w)/W."""
    filt = make_filter(2 * np.pi * 25.0, 3, PERIOD)
    t = np.arange(0.0, 3.0, PERIOD)
    freq = 2 * np.pi / 1.5
    y, yd, ydd = derivatives(filt, np.sin(freq * t), 3)
    delay = 3 * np.arctan(freq / filt.bandwidth) / freq + PERIOD / 2  # (the hold: half a step)
    gain = (1 + (freq / filt.bandwidth) ** 2) ** -1.5
    late = t > 0.5
    shifted = freq * (t[late] - delay)
    np.testing.assert_allclose(y[late], gain * np.sin(shifted), atol=1e-6)
    np.testing.assert_allclose(yd[late], gain * freq * np.cos(shifted), atol=1e-6 * freq)
    # s^2 H passes some of the held samples' sawtooth (amplitude W T / 2 at 1/T): 0.3 %
    np.testing.assert_allclose(ydd[late], -gain * freq**2 * np.sin(shifted), atol=5e-3 * freq**2)


def test_the_filter_is_causal_and_starts_at_rest():
    filt = make_filter(100.0, 3, PERIOD)
    rng = np.random.default_rng(0)
    y = 5.0 + rng.normal(size=(1000, 2))
    later = y.copy()
    later[600:] += 100.0
    for a, b in zip(derivatives(filt, y, 3), derivatives(filt, later, 3), strict=True):
        np.testing.assert_array_equal(a[:600], b[:600])
    constant = derivatives(filt, np.full((50, 1), 7.0), 3)
    np.testing.assert_allclose(constant[0], 7.0, rtol=1e-9)
    np.testing.assert_allclose(constant[1], 0.0, atol=1e-8)


def test_bad_settings_are_refused():
    with pytest.raises(ConfigError, match="not below the Nyquist frequency"):
        make_filter(1e5, 3, PERIOD)
    with pytest.raises(ConfigError, match="order 1 must be >= 2"):
        make_filter(10.0, 1, PERIOD)
    with pytest.raises(ConfigError, match="must be positive"):
        make_filter(-1.0, 3, PERIOD)
    with pytest.raises(ConfigError, match=r"4 outputs asked; allowed 1 \.\. 3"):
        derivatives(make_filter(10.0, 3, PERIOD), np.zeros(10), 4)
    with pytest.raises(ConfigError, match="samples are not uniform"):
        sample_period(np.array([0.0, 1.0, 3.0]))
    assert sample_period(np.arange(5) * 0.1) == pytest.approx(0.1)
