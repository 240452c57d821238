"""The `[[faults]]` list of a resolved configuration as typed `Fault`s."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.faults.base import Fault
from hydftc.faults.registry import MAGNITUDE_ALIAS, FaultTypeRegistry

DEFAULT_TYPE = "internal_leakage"  # the paper's fault: the type of an entry that names none


def upgraded_entry(entry: Mapping[str, Any]) -> dict[str, Any]:
    """An entry in today's form: `type` given, `magnitude` for the older `final`."""
    out = dict(entry)
    out.setdefault("type", DEFAULT_TYPE)
    if MAGNITUDE_ALIAS in out and "magnitude" not in out:
        out["magnitude"] = out.pop(MAGNITUDE_ALIAS)
    return out


def parse_fault(index: int, entry: Mapping[str, Any], types: FaultTypeRegistry) -> Fault:
    """One resolved `[[faults]]` entry as a `Fault` (a missing optional field takes its default).

    Raises:
        ConfigError: If the entry lacks a required field.
    """
    entry = upgraded_entry(entry)
    fault_type = types.get(entry["type"])
    schema = types.schema(fault_type.name)
    missing = [key for key, f in schema.items() if f.default is None and key not in entry]
    if missing:
        raise ConfigError(f"faults[{index}] ({fault_type.name}) lacks {', '.join(missing)}")
    entry = {**{key: f.default for key, f in schema.items() if f.default is not None}, **entry}
    return Fault(
        index=index, type=fault_type.name, target=fault_type.target(entry),
        profile=entry["profile"], onset=float(entry["onset"]),
        magnitude=float(entry["magnitude"]), rate=float(entry["rate"]),
        duration=float(entry["duration"]), period=float(entry["period"]),
        duty=float(entry["duty"]), seed=int(entry["seed"]), parameters=entry,
    )


def parse_faults(entries: Sequence[Mapping[str, Any]], types: FaultTypeRegistry) -> tuple:
    """The resolved config's ``faults`` list as a tuple of `Fault`s, in config order."""
    return tuple(parse_fault(k, entry, types) for k, entry in enumerate(entries))


def fault_labels(entries: Sequence[Mapping[str, Any]], types: FaultTypeRegistry) -> list[str]:
    """"faults[k] type target" of each entry (the record's fault columns)."""
    return [fault.label for fault in parse_faults(entries, types)]


def fault_units(entries: Sequence[Mapping[str, Any]], types: FaultTypeRegistry) -> list[str]:
    """The unit of each entry's value (`FaultType.unit`; the record's fault columns)."""
    return [types.get(fault.type).value_unit(fault.parameters)
            for fault in parse_faults(entries, types)]


def fault_actuators(
    entries: Sequence[Mapping[str, Any]], actuator_names: Sequence[str],
    joint_names: Sequence[str], types: FaultTypeRegistry,
) -> np.ndarray:
    """Which actuators each fault concerns (F, n) [bool], from its target fields.

    ``actuator`` names one; ``joint`` the actuator driving that joint (actuator i drives joint
    i); ``supply`` every actuator (the figures and the replay do not resolve supplies).
    """
    faults = parse_faults(entries, types)
    concerns = np.zeros((len(faults), len(actuator_names)), dtype=bool)
    for k, fault in enumerate(faults):
        target = fault.parameters
        if target.get("actuator") in actuator_names:
            concerns[k, list(actuator_names).index(target["actuator"])] = True
        elif target.get("joint") in joint_names:
            concerns[k, list(joint_names).index(target["joint"])] = True
        elif target.get("supply"):
            concerns[k, :] = True
    return concerns
