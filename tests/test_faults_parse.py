"""The `[[faults]]` list as typed `Fault`s (`hydftc.faults.parse`)."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError, RegistryError
from hydftc.faults import fault_types
from hydftc.faults.parse import (
    DEFAULT_TYPE,
    fault_actuators,
    fault_labels,
    parse_fault,
    parse_faults,
    upgraded_entry,
)
from hydftc.faults.registry import COMMON_FIELDS

LEAK = {"actuator": "hip_cylinder", "onset": 1.0, "magnitude": 1e-9}


def test_an_entry_without_type_is_the_papers_leakage_and_final_is_magnitude():
    entry = {"actuator": "hip_cylinder", "onset": 1.0, "final": 2e-9}
    assert upgraded_entry(entry) == {"actuator": "hip_cylinder", "onset": 1.0,
                                     "type": DEFAULT_TYPE, "magnitude": 2e-9}
    assert "type" not in entry and "final" in entry  # the caller's entry is left alone
    both = upgraded_entry({"type": "valve_bias", "magnitude": 1.0, "final": 3.0})
    assert both["type"] == "valve_bias" and both["magnitude"] == 1.0


def test_missing_optional_fields_take_their_defaults():
    fault = parse_fault(3, LEAK, fault_types)
    assert (fault.index, fault.type, fault.target, fault.label) == (
        3, "internal_leakage", "hip_cylinder", "faults[3] internal_leakage hip_cylinder")
    for key in ("profile", "rate", "duration", "period", "duty", "seed"):
        assert getattr(fault, key) == COMMON_FIELDS[key].default
    assert (fault.onset, fault.magnitude) == (1.0, 1e-9)
    assert fault.parameters["actuator"] == "hip_cylinder"


def test_given_fields_win_and_numbers_are_typed():
    fault = parse_fault(0, {**LEAK, "profile": "ramp", "duration": 2, "seed": 7.0}, fault_types)
    assert fault.profile == "ramp" and fault.duration == 2.0 and fault.seed == 7
    assert isinstance(fault.duration, float) and isinstance(fault.seed, int)


@pytest.mark.parametrize(("entry", "message"), [
    ({"type": "external_leakage", "actuator": "hip_cylinder", "onset": 1.0},
     r"^faults\[4\] \(external_leakage\) lacks magnitude$"),
    ({"actuator": "hip_cylinder"}, r"^faults\[4\] \(internal_leakage\) lacks onset, magnitude$"),
])
def test_a_missing_required_field_is_a_one_line_error(entry, message):
    with pytest.raises(ConfigError, match=message):
        parse_fault(4, entry, fault_types)


def test_an_unknown_type_is_a_registry_error_with_the_nearest_name():
    with pytest.raises(RegistryError, match=r"unknown fault type 'internal_leak'.*did you mean "
                                            r"'internal_leakage'") as info:
        parse_fault(0, {**LEAK, "type": "internal_leak"}, fault_types)
    assert "\n" not in str(info.value)


def test_parse_faults_keeps_config_order_and_labels():
    entries = [LEAK, {"type": "valve_bias", "actuator": "knee_cylinder", "onset": 2.0,
                      "magnitude": 0.1}]
    faults = parse_faults(entries, fault_types)
    assert [f.index for f in faults] == [0, 1]
    assert fault_labels(entries, fault_types) == ["faults[0] internal_leakage hip_cylinder",
                                                 "faults[1] valve_bias knee_cylinder"]
    assert parse_faults([], fault_types) == ()


def test_fault_actuators_from_actuator_joint_or_supply():
    entries = [
        {**LEAK, "actuator": "knee_cylinder"},
        {"type": "position_sensor", "joint": "hip_fe", "onset": 1.0, "magnitude": 0.01},
        {"type": "supply_pressure_drop", "supply": "main", "onset": 1.0, "magnitude": 1e6},
    ]
    concerns = fault_actuators(entries, ["hip_cylinder", "knee_cylinder"], ["hip_fe", "knee_fe"],
                               fault_types)
    assert concerns.dtype == np.bool_
    np.testing.assert_array_equal(concerns, [[False, True], [True, False], [True, True]])
