"""Diagnoser registry: names -> diagnoser classes, lazily imported, with "did you mean" on a miss.

Users add a diagnoser without editing hydftc, either with a call::

    from hydftc.diagnosers import registry
    registry.register("mine", "my_package.my_module:MyDiagnoser")

or through the ``hydftc.diagnosers`` entry-point group of their own package::

    [project.entry-points."hydftc.diagnosers"]
    mine = "my_package.my_module:MyDiagnoser"

An entry is a `Diagnoser` subclass, called with the robot and the diagnoser's parameters.
"""

from __future__ import annotations

from typing import Any

from hydftc.core.errors import RegistryError
from hydftc.core.registry import EntryPointRegistry
from hydftc.diagnosers.base import Diagnoser
from hydftc.model.robot import Robot

ENTRY_POINT_GROUP = "hydftc.diagnosers"


class DiagnoserRegistry(EntryPointRegistry[type[Diagnoser]]):
    """Maps diagnoser names to `Diagnoser` subclasses or to "module:Class" entry points."""

    kind = "diagnoser"
    group = ENTRY_POINT_GROUP

    def get(self, name: str) -> type[Diagnoser]:
        """The class registered under `name`, imported on first use."""
        return self.entry(name)

    def make(self, name: str, robot: Robot, **params: Any) -> Diagnoser:
        """Build the diagnoser `name` for `robot` with `params` (validated by its schema)."""
        return self.get(name)(robot, **params)

    def _checked(self, name: str, target: str, entry: Any) -> type[Diagnoser]:
        if not (isinstance(entry, type) and issubclass(entry, Diagnoser)):
            raise RegistryError(f"diagnoser {name!r}: {target!r} is not a "
                                "hydftc.diagnosers.Diagnoser subclass")
        return entry


def default_registry() -> DiagnoserRegistry:
    """A registry holding `residual_bank` (isolating) and `leakage_only` (the paper's eq. 26)."""
    reg = DiagnoserRegistry()
    reg.register("residual_bank", "hydftc.diagnosers.residual_bank:ResidualBank")
    reg.register("leakage_only", "hydftc.diagnosers.leakage_only:LeakageOnly")
    return reg


registry = default_registry()
