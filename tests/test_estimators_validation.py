"""The estimator factories' checks (`hydftc.estimators.validation`): one-line ConfigErrors."""

import math

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.estimators.validation import bounded_scalar, positive_vector


def test_positive_vector_accepts_a_scalar_or_a_list():
    out = positive_vector("gain", 2, "1/s")
    assert out.dtype == np.float64 and out.tolist() == [2.0]
    np.testing.assert_array_equal(positive_vector("gain", [1.0, 0.5], "1/s"), [1.0, 0.5])


@pytest.mark.parametrize(("value", "message"), [
    ([], r"^gain must be a scalar or a non-empty 1-D array \(one per channel\) \[1/s\]; got "
         r"shape \(0,\)$"),
    ([[1.0, 2.0]], r"got shape \(1, 2\)$"),
    ([1.0, 0.0], r"^gain\[1\] = 0\.0 \[1/s\] out of range; allowed \(0, inf\) 1/s$"),
    ([-1.0, 2.0], r"^gain\[0\] = -1\.0 \[1/s\]"),
    ([1.0, 2.0, math.nan], r"^gain\[2\] = nan"),
    ([math.inf], r"^gain\[0\] = inf"),
])
def test_positive_vector_rejects(value, message):
    with pytest.raises(ConfigError, match=message) as info:
        positive_vector("gain", value, "1/s")
    assert "\n" not in str(info.value)


def test_bounded_scalar_accepts_positive_and_optionally_zero():
    assert bounded_scalar("period", "0.001", "s") == 0.001
    assert bounded_scalar("onset", 0, "s", allow_zero=True) == 0.0


@pytest.mark.parametrize(("value", "allow_zero", "message"), [
    (0.0, False, r"^period = 0\.0 \[s\] out of range; allowed \(0, inf\) s$"),
    (-1e-3, True, r"^period = -0\.001 \[s\] out of range; allowed \[0, inf\) s$"),
    (math.inf, False, r"^period = inf \[s\] out of range"),
    (math.nan, True, r"^period = nan \[s\] out of range"),
    ("fast", False, r"^period = 'fast' \[s\] is not a number; allowed \(0, inf\) s$"),
    (None, False, r"^period = None \[s\] is not a number"),
])
def test_bounded_scalar_rejects(value, allow_zero, message):
    with pytest.raises(ConfigError, match=message):
        bounded_scalar("period", value, "s", allow_zero=allow_zero)


@pytest.mark.parametrize("value", ["fast", [[1.0], [1.0, 2.0]]])
def test_positive_vector_rejects_a_non_number_naming_the_parameter(value):
    with pytest.raises(ConfigError, match=r"^gain"):
        positive_vector("gain", value, "1/s")
