"""One configuration value (`hydftc.core.schema`): Field, its allowed range, per_joint."""

import dataclasses
import math

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.core.schema import Field, nonnegative, per_joint, positive


@pytest.mark.parametrize(("field", "allowed"), [
    (Field("float", unit="Pa", low=0.0, high=1e7), "[0, 1e+07] Pa"),
    (Field("float", low=0.0, high=1.0, low_open=True), "(0, 1]"),
    (Field("int"), "[-inf, inf]"),
    (Field("str", choices=("cap", "rod")), "one of 'cap', 'rod'"),
    (Field("str"), "a string"),
    (Field("path"), "a path string"),
    (Field("bool"), "true or false"),
    (positive("s"), "(0, inf] s"),
    (positive("s", high=2.0), "(0, 2] s"),
    (nonnegative("m^3/(s sqrt(Pa))"), "[0, inf] m^3/(s sqrt(Pa))"),
])
def test_allowed_range_text(field, allowed):
    assert field.allowed() == allowed


def test_positive_and_nonnegative_fields():
    assert positive("s", 0.5) == Field("float", 0.5, "s", 0.0, math.inf, low_open=True)
    assert nonnegative("N", 1.0, high=3.0) == Field("float", 1.0, "N", 0.0, 3.0)
    assert Field("float").default is None  # required


def test_field_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Field("float").low = 1.0  # type: ignore[misc]


def test_per_joint_broadcasts_a_scalar_and_keeps_a_list():
    np.testing.assert_array_equal(per_joint("a.b", 2.5, 3), [2.5, 2.5, 2.5])
    np.testing.assert_array_equal(per_joint("a.b", [7], 2), [7.0, 7.0])
    out = per_joint("a.b", [1, 2, 3], 3)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, [1.0, 2.0, 3.0])


def test_per_joint_rejects_another_length_naming_the_key():
    with pytest.raises(ConfigError, match=r"^controller\.k1 has 2 values; the robot has 3 "
                                          r"joints$"):
        per_joint("controller.k1", [1.0, 2.0], 3)


def test_allowed_range_shows_integer_bounds_exactly():
    assert Field("int", 0, "", 0, 2**32 - 1).allowed() == "[0, 4294967295]"


def test_per_joint_refuses_a_nested_list():
    with pytest.raises(ConfigError, match="a.b"):
        per_joint("a.b", [[1.0, 2.0], [3.0, 4.0]], 4)
