"""The fault-type registry: names -> declarations, with "did you mean" on a miss."""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from typing import Any

from hydftc.core.errors import RegistryError
from hydftc.core.schema import Field, nonnegative, positive
from hydftc.faults.base import FaultType

PROFILES = ("step", "ramp", "exponential", "intermittent")

# Fields every fault type has besides its magnitude and its own parameters.
COMMON_FIELDS: dict[str, Field] = {
    "type": Field("str"),
    "profile": Field("str", "exponential", choices=PROFILES),
    "onset": nonnegative("s"),
    "rate": positive("1/s", 0.5),
    "duration": positive("s", 1.0),
    "period": positive("s", 1.0),
    "duty": Field("float", 0.5, "", 0.0, 1.0, low_open=True),
    "seed": Field("int", 0, "", 0, 2**32 - 1),
}
# Older configs and records name the magnitude of a leakage fault "final".
MAGNITUDE_ALIAS = "final"


class FaultTypeRegistry:
    """Maps fault-type names to their `FaultType` declarations."""

    def __init__(self) -> None:
        self._types: dict[str, FaultType] = {}

    def register(self, fault_type: FaultType, *, replace: bool = False) -> None:
        """Add a fault type (replace=True to redeclare an existing name)."""
        clash = set(fault_type.parameters) & (set(COMMON_FIELDS) | {"magnitude"})
        if clash:
            raise RegistryError(
                f"fault type {fault_type.name!r}: parameter {sorted(clash)[0]!r} is a common "
                f"fault field; common fields: {', '.join(COMMON_FIELDS)}, magnitude"
            )
        if not (callable(fault_type.unit) or fault_type.unit):
            raise RegistryError(
                f"fault type {fault_type.name!r}: unit = {fault_type.unit!r}; give the unit of "
                "its value on its channels (a string such as 'Pa' or '-', or a function of the "
                f"entry), e.g. its magnitude's {fault_type.magnitude.unit!r} if that is what "
                "its effects apply"
            )
        if fault_type.name in self._types and not replace:
            raise RegistryError(
                f"fault type {fault_type.name!r} is already registered (use replace=True)"
            )
        self._types[fault_type.name] = fault_type

    def unregister(self, name: str) -> None:
        """Remove a fault type (tests, notebooks)."""
        self.get(name)
        del self._types[name]

    def names(self) -> list[str]:
        """Registered type names, in registration order."""
        return list(self._types)

    def get(self, name: Any) -> FaultType:
        """The declaration of `name`; an unknown name lists the known ones."""
        if isinstance(name, str) and name in self._types:
            return self._types[name]
        names = self.names()
        close = difflib.get_close_matches(str(name), names, n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise RegistryError(f"unknown fault type {name!r}; known: {', '.join(names)}{hint}")

    def all_fields(self) -> dict[str, Field]:
        """Every field any registered type has (to check a dotted key such as faults[0].mode)."""
        fields: dict[str, Field] = {**COMMON_FIELDS}
        for name in self._types:
            fields.update({k: v for k, v in self.schema(name).items() if k not in fields})
        if "internal_leakage" in self._types:  # the older name of a leakage magnitude
            fields[MAGNITUDE_ALIAS] = self.get("internal_leakage").magnitude
        return fields

    def schema(self, name: Any) -> Mapping[str, Field]:
        """The config schema of one `[[faults]]` entry of type `name`."""
        fault_type = self.get(name)
        return {**COMMON_FIELDS, "magnitude": fault_type.magnitude, **fault_type.parameters}
