"""Disturbance signals and the matched coupling (`hydftc.scenario.disturbances`)."""

import math

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario.disturbances import (
    MATCHED_INTERPRETATIONS,
    external_force,
    matched_coupling,
    matched_disturbances,
)
from hydftc.scenario.profiles import PROFILE_CODES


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


def test_matched_interpretations_are_the_accepted_ones():
    for interpretation in MATCHED_INTERPRETATIONS:
        to_p1, to_p2 = matched_coupling(interpretation, np.ones(2), np.ones(2))
        assert to_p1.shape == to_p2.shape == (2,)


def test_external_force_is_zero_before_its_onset_and_steps_to_its_amplitude(leg,
                                                                               quiet_disturbances):
    force = np.array([1.0, -2.0, 3.0])  # [N]
    dist = quiet_disturbances(leg, force=force, force_kind=PROFILE_CODES["step"],
                              force_onset=1.5)
    out = np.full(3, np.nan)
    external_force(dist, 1.4999, out)
    np.testing.assert_array_equal(out, 0.0)
    external_force(dist, 1.5, out)
    np.testing.assert_array_equal(out, force)
