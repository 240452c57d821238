"""The fault-type registry and the validation of `[[faults]]` entries in configs."""

import pytest
from short_scenarios import FAULT_EXAMPLES

from hydftc.core.errors import ConfigError, RegistryError
from hydftc.core.schema import nonnegative
from hydftc.faults import (
    BUILTIN_TYPES,
    Effect,
    FaultType,
    FaultTypeRegistry,
    fault_types,
    fault_units,
    parse_faults,
)
from hydftc.simulation.config import load_config

CATALOGUE = ("internal_leakage", "external_leakage", "supply_pressure_drop", "valve_gain_loss",
             "valve_bias", "pump_wear", "relief_stuck_open", "position_sensor", "pressure_sensor",
             "supply_sensor")


def test_catalogue_holds_the_issue_types():
    assert tuple(fault_types.names()) == CATALOGUE
    assert [t.name for t in BUILTIN_TYPES] == list(CATALOGUE)


def test_unknown_type_lists_known_with_nearest():
    with pytest.raises(RegistryError, match=r"unknown fault type 'valve_bais'; known: "
                       r"internal_leakage, .*; did you mean 'valve_bias'\?"):
        fault_types.get("valve_bais")


def _toy(name="toy", parameters=None, unit="Pa"):
    return FaultType(name, "toy", nonnegative("Pa"), parameters or {},
                     lambda fault, robot: (Effect("supply_drop", 0, fault.magnitude),),
                     lambda entry: "toy target", unit=unit)


def test_register_rejects_duplicates_and_common_field_names():
    registry = FaultTypeRegistry()
    registry.register(_toy())
    with pytest.raises(RegistryError, match="already registered"):
        registry.register(_toy())
    registry.register(_toy(), replace=True)
    with pytest.raises(RegistryError, match="'onset' is a common fault field"):
        registry.register(_toy("other", {"onset": nonnegative("s")}))
    with pytest.raises(ConfigError, match="Python identifier"):
        _toy("not a name")


# The unit of each built-in type's value (the record's fault column), per mode where it has them.
VALUE_UNITS = {
    "internal_leakage": "m^3/(s sqrt(Pa))",
    "external_leakage": "m^3/(s sqrt(Pa))",
    "supply_pressure_drop": "Pa",
    "valve_gain_loss": "-",
    "valve_bias": "V",
    "pump_wear": "-",
    "relief_stuck_open": "-",
    "position_sensor": {"bias": "rad", "drift": "rad", "stuck": "-", "noise": "rad"},
    "pressure_sensor": {"bias": "Pa", "stuck": "-", "gain": "-"},
    "supply_sensor": {"bias": "Pa", "stuck": "-", "gain": "-"},
}


@pytest.mark.parametrize("name", fault_types.names())
def test_every_registered_type_declares_the_unit_of_its_value(paper_config_path, name):
    """A unit for every mode of every type, the built-ins' as `VALUE_UNITS` lists them."""
    fault_type = fault_types.get(name)
    modes = fault_type.parameters["mode"].choices if "mode" in fault_type.parameters else (None,)
    expected = VALUE_UNITS[name]
    for mode in modes:
        entry = {**FAULT_EXAMPLES[name], **({"mode": mode} if mode else {})}
        (unit,) = fault_units(load_config(paper_config_path, {"faults": [entry]})["faults"])
        assert unit, (name, mode)
        assert unit == (expected[mode] if mode else expected), (name, mode)


@pytest.mark.parametrize("unit", [None, ""])
def test_a_type_without_a_unit_is_refused(unit):
    with pytest.raises(RegistryError, match=rf"fault type 'toy': unit = {unit!r}; give the unit "
                       r"of its value on its channels \(a string such as 'Pa' or '-', or a "
                       r"function of the entry\), e.g. its magnitude's 'Pa'"):
        FaultTypeRegistry().register(_toy(unit=unit))


def test_a_unit_can_depend_on_the_entry():
    registry = FaultTypeRegistry()
    registry.register(_toy(unit=lambda entry: "Pa" if entry["magnitude"] > 1 else "-"))
    entries = [{"type": "toy", "onset": 0.0, "magnitude": m} for m in (2.0, 0.5)]
    assert fault_units(entries, registry) == ["Pa", "-"]


def test_effect_on_unknown_channel_is_an_error():
    with pytest.raises(ConfigError, match="unknown channel 'valve_gian'; channels: "):
        Effect("valve_gian", 0, 1.0)


def _config(paper_config_path, **fault):
    return load_config(paper_config_path, {"faults": [fault]})


def test_old_form_final_reads_as_internal_leakage(paper_config_path):
    config = _config(paper_config_path, actuator="hip_cylinder", onset=1.0, final=1e-9)
    (fault,) = parse_faults(config["faults"])
    assert (fault.type, fault.magnitude, fault.target) == ("internal_leakage", 1e-9,
                                                          "hip_cylinder")
    assert "final" not in config["faults"][0]


@pytest.mark.parametrize(("entry", "message"), [
    ({"type": "valve_bais", "actuator": "hip_cylinder", "onset": 1.0, "magnitude": 0.1},
     r"faults\[0\]\.type: unknown fault type 'valve_bais'.*did you mean 'valve_bias'"),
    ({"type": "pressure_sensor", "joint": "knee_fe", "onset": 1.0},
     r"unknown key faults\[0\]\.joint; valid keys: .*actuator, chamber, mode"),
    ({"type": "pressure_sensor", "actuator": "hip_cylinder", "chamber": "head", "onset": 1.0},
     r"faults\[0\]\.chamber = 'head' is not allowed; one of 'cap', 'rod'"),
    ({"type": "valve_gain_loss", "actuator": "hip_cylinder", "onset": 1.0, "magnitude": 1.5},
     r"faults\[0\]\.magnitude = 1\.5 - \(remaining factor on k_q\) is out of range; "
     r"allowed \(0, 1\]"),
    ({"type": "internal_leakage", "actuator": "hip_cylinder", "onset": -1.0, "magnitude": 0.0},
     r"faults\[0\]\.onset = -1\.0 s is out of range"),
    ({"type": "internal_leakage", "actuator": "hip_cylinder", "onset": 1.0, "magnitude": 1e-9,
      "duty": 0.0}, r"faults\[0\]\.duty = 0\.0 is out of range; allowed \(0, 1\]"),
    ({"type": "external_leakage", "actuator": "hip_cylinder", "onset": 1.0},
     r"missing required key faults\[0\]\.magnitude"),
])
def test_bad_fault_entries_are_one_line_errors(paper_config_path, entry, message):
    with pytest.raises(ConfigError, match=message) as info:
        _config(paper_config_path, **entry)
    assert "\n" not in str(info.value)
    assert str(info.value).startswith(str(paper_config_path))
