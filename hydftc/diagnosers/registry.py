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

from importlib.metadata import entry_points
from typing import Any

from hydftc.core.errors import RegistryError
from hydftc.core.registry import closest_name, import_target
from hydftc.diagnosers.base import Diagnoser
from hydftc.model.robot import Robot

ENTRY_POINT_GROUP = "hydftc.diagnosers"


class DiagnoserRegistry:
    """Maps diagnoser names to `Diagnoser` subclasses or to "module:Class" entry points."""

    def __init__(self) -> None:
        self._entries: dict[str, type[Diagnoser] | str] = {}
        self._plugins_loaded = False

    def register(self, name: str, entry: type[Diagnoser] | str, *, replace: bool = False) -> None:
        """Register `entry` (a Diagnoser subclass or "module:Class") under `name`."""
        if not name.isidentifier():
            raise RegistryError(f"diagnoser name {name!r} must be a Python identifier")
        if name in self._entries and not replace:
            raise RegistryError(f"diagnoser {name!r} is already registered (use replace=True)")
        self._entries[name] = entry

    def unregister(self, name: str) -> None:
        """Remove `name` (tests, notebooks)."""
        self.get(name)
        del self._entries[name]

    def names(self) -> list[str]:
        """Registered names, sorted, including installed plugins."""
        self._load_plugins()
        return sorted(self._entries)

    def get(self, name: str) -> type[Diagnoser]:
        """The class registered under `name`, imported on first use."""
        self._load_plugins()
        if name not in self._entries:
            names = sorted(self._entries)
            close = closest_name(name, names)
            hint = f" Did you mean {close!r}?" if close else ""
            raise RegistryError(f"Unknown diagnoser {name!r}; registered: {', '.join(names)}."
                                f"{hint}")
        entry = self._entries[name]
        if isinstance(entry, str):
            entry = import_target("diagnoser", name, entry)
            if not (isinstance(entry, type) and issubclass(entry, Diagnoser)):
                raise RegistryError(f"diagnoser {name!r}: {self._entries[name]!r} is not a "
                                    "hydftc.diagnosers.Diagnoser subclass")
            self._entries[name] = entry
        return entry

    def make(self, name: str, robot: Robot, **params: Any) -> Diagnoser:
        """Build the diagnoser `name` for `robot` with `params` (validated by its schema)."""
        return self.get(name)(robot, **params)

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        for ep in entry_points(group=ENTRY_POINT_GROUP):
            self._entries.setdefault(ep.name, ep.value)


def default_registry() -> DiagnoserRegistry:
    """A registry holding `residual_bank` (isolating) and `leakage_only` (the paper's eq. 26)."""
    reg = DiagnoserRegistry()
    reg.register("residual_bank", "hydftc.diagnosers.residual_bank:ResidualBank")
    reg.register("leakage_only", "hydftc.diagnosers.leakage_only:LeakageOnly")
    return reg


registry = default_registry()
