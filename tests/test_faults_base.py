"""Fault declarations and parsed faults (`hydftc.faults.base`): Effect, Fault, FaultType."""

import dataclasses

import pytest

from hydftc.core.errors import ConfigError
from hydftc.core.schema import nonnegative
from hydftc.faults.base import Effect, Fault, FaultType


def _fault(**changes):
    fields = dict(index=2, type="valve_bias", target="knee_cylinder", profile="step", onset=1.0,
                  magnitude=0.1, rate=0.5, duration=1.0, period=1.0, duty=0.5, seed=0,
                  parameters={"actuator": "knee_cylinder", "mode": "x"})
    return Fault(**{**fields, **changes})


def test_effect_on_unknown_channel_is_an_error():
    with pytest.raises(ConfigError, match="unknown channel 'valve_gian'; channels: "):
        Effect("valve_gian", 0, 1.0)


def test_effect_defaults_to_following_the_profile():
    effect = Effect("supply_drop", 1, 2e6)
    assert (effect.channel, effect.row, effect.magnitude, effect.drift) == ("supply_drop", 1,
                                                                            2e6, False)
    with pytest.raises(dataclasses.FrozenInstanceError):
        effect.row = 0  # type: ignore[misc]


def test_fault_label_names_index_type_and_target():
    assert _fault().label == "faults[2] valve_bias knee_cylinder"


def test_fault_fail_is_a_one_line_error_naming_field_value_and_allowed():
    error = _fault().fail("mode", "one of 'a', 'b'")
    assert isinstance(error, ConfigError)
    assert str(error) == ("faults[2].mode = 'x' (type 'valve_bias') is not allowed; "
                          "one of 'a', 'b'")
    assert "faults[2].chamber = None" in str(_fault().fail("chamber", "cap"))


@pytest.mark.parametrize("name", ["pump wear", "2nd", "", "a-b"])
def test_fault_type_name_must_be_an_identifier(name):
    with pytest.raises(ConfigError, match=rf"^fault type name '{name}' must be a Python "
                                          r"identifier$"):
        FaultType(name, "toy", nonnegative("Pa"), {}, lambda f, r: (), lambda e: "")
    assert FaultType("pump_wear", "toy", nonnegative("Pa"), {}, lambda f, r: (),
                     lambda e: "").leakage is False
