"""Time profiles (`hydftc.scenario.profiles`): none, step, ramp, exponential."""

import math

import numpy as np
import pytest

from hydftc.scenario.profiles import (
    PROFILE_CODES,
    PROFILE_DRIFT,
    PROFILE_EXPONENTIAL,
    PROFILE_INTERMITTENT,
    PROFILE_NONE,
    PROFILE_RAMP,
    PROFILE_STEP,
    SATURATED_EXPONENT,
    profile_value,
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


def test_profile_codes_name_the_constants():
    assert PROFILE_CODES == {"none": PROFILE_NONE, "step": PROFILE_STEP, "ramp": PROFILE_RAMP,
                             "exponential": PROFILE_EXPONENTIAL,
                             "intermittent": PROFILE_INTERMITTENT, "drift": PROFILE_DRIFT}
    assert len(set(PROFILE_CODES.values())) == len(PROFILE_CODES)


@pytest.mark.parametrize("kind", ["step", "ramp", "exponential"])
def test_every_profile_is_zero_before_its_onset_and_monotone_after(kind):
    onset, final, rate = 2.0, -3.5, 0.8  # [s], [-], [1/s]
    times = np.linspace(0.0, 20.0, 401)
    values = np.array([profile_value(PROFILE_CODES[kind], onset, final, rate, t) for t in times])
    assert np.all(values[times < onset] == 0.0)
    after = values[times >= onset]
    assert np.all(np.diff(after) <= 0.0)  # final < 0: non-increasing towards final
    assert np.all(np.abs(after) <= abs(final))
