"""Faults as an open, typed catalogue: declarations, registry, parsing and compiled arrays.

A fault type is declared once (`FaultType`: schema, units, bounds, where it acts) and registered
in `fault_types`; the built-in catalogue is `hydftc.faults.catalogue`. The config validates each
``[[faults]]`` entry against its type's schema, `parse_faults` turns the resolved list into
`Fault`s that everything downstream reads, and `fault_table` into the arrays the compiled loop
evaluates. docs/developer-notes.md shows how to add a type.

May import `core`, `compiler`, `model`, `actuators` and `scenario` (its level).
"""

from hydftc.faults.base import Effect, Fault, FaultType, UnitFunction
from hydftc.faults.catalogue import BUILTIN_TYPES, supplies
from hydftc.faults.channels import CHANNELS, Channel
from hydftc.faults.parse import DEFAULT_TYPE, parse_fault, upgraded_entry
from hydftc.faults.parse import fault_actuators as _fault_actuators
from hydftc.faults.parse import fault_labels as _fault_labels
from hydftc.faults.parse import fault_units as _fault_units
from hydftc.faults.parse import parse_faults as _parse_faults
from hydftc.faults.registry import COMMON_FIELDS, FaultTypeRegistry
from hydftc.faults.table import FaultTable, quiet_table
from hydftc.faults.table import fault_table as _fault_table


def default_fault_types() -> FaultTypeRegistry:
    """A registry holding the built-in catalogue."""
    registry = FaultTypeRegistry()
    for fault_type in BUILTIN_TYPES:
        registry.register(fault_type)
    return registry


fault_types = default_fault_types()


def parse_faults(entries, types: FaultTypeRegistry = fault_types) -> tuple[Fault, ...]:
    """The resolved config's ``faults`` list as `Fault`s (types from `fault_types`)."""
    return _parse_faults(entries, types)


def fault_labels(entries, types: FaultTypeRegistry = fault_types) -> list[str]:
    """"faults[k] type target" of each resolved ``faults`` entry."""
    return _fault_labels(entries, types)


def fault_units(entries, types: FaultTypeRegistry = fault_types) -> list[str]:
    """The unit of each resolved ``faults`` entry's value (`FaultType.unit`)."""
    return _fault_units(entries, types)


def fault_actuators(entries, actuator_names, joint_names,
                    types: FaultTypeRegistry = fault_types):
    """Which actuators each resolved ``faults`` entry concerns (F, n) [bool]."""
    return _fault_actuators(entries, actuator_names, joint_names, types)


def fault_table(faults, robot, types: FaultTypeRegistry = fault_types) -> FaultTable:
    """The compiled arrays of parsed faults on a robot (types from `fault_types`)."""
    return _fault_table(faults, robot, types)


__all__ = [
    "CHANNELS",
    "COMMON_FIELDS",
    "DEFAULT_TYPE",
    "Channel",
    "Effect",
    "Fault",
    "FaultTable",
    "FaultType",
    "FaultTypeRegistry",
    "UnitFunction",
    "default_fault_types",
    "fault_actuators",
    "fault_labels",
    "fault_table",
    "fault_types",
    "fault_units",
    "parse_fault",
    "parse_faults",
    "quiet_table",
    "supplies",
    "upgraded_entry",
]
