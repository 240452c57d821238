"""Controller registry: names -> factories, lazily imported, with "did you mean" on a miss.

Users add a controller without editing hydftc, either with a call::

    from hydftc.controllers import registry
    registry.register("mine", "my_package.my_module:make_controller")

or through the ``hydftc.controllers`` entry-point group of their own package::

    [project.entry-points."hydftc.controllers"]
    mine = "my_package.my_module:make_controller"

A factory is called with a `ControllerContext` and returns a `Controller`.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import entry_points

from hydftc.controllers.base import Controller, ControllerContext
from hydftc.controllers.names import BUILTIN_CONTROLLERS
from hydftc.core.errors import RegistryError
from hydftc.core.registry import closest_name, import_target

Factory = Callable[[ControllerContext], Controller]
ENTRY_POINT_GROUP = "hydftc.controllers"


class ControllerRegistry:
    """Maps controller names to factories or to "module:attribute" entry points."""

    def __init__(self) -> None:
        self._entries: dict[str, Factory | str] = {}
        self._plugins_loaded = False

    def register(self, name: str, factory: Factory | str, *, replace: bool = False) -> None:
        """Register `factory` (a callable or "module:attribute") under `name`."""
        if not name.isidentifier():
            raise RegistryError(f"controller name {name!r} must be a Python identifier")
        if name in self._entries and not replace:
            raise RegistryError(f"controller {name!r} is already registered (use replace=True)")
        self._entries[name] = factory

    def names(self) -> list[str]:
        """Registered names, sorted, including installed plugins."""
        self._load_plugins()
        return sorted(self._entries)

    def factory(self, name: str) -> Factory:
        """The factory registered under `name`, imported on first use."""
        self._load_plugins()
        if name not in self._entries:
            raise RegistryError(self._unknown(name))
        entry = self._entries[name]
        if isinstance(entry, str):
            entry = import_target("controller", name, entry)
            self._entries[name] = entry
        return entry

    def make(self, name: str, context: ControllerContext) -> Controller:
        """Build the controller `name` for `context`."""
        controller = self.factory(name)(context)
        if not isinstance(controller, Controller):
            raise RegistryError(
                f"factory of controller {name!r} returned {type(controller).__name__}, "
                "not a hydftc.controllers.Controller"
            )
        return controller

    def _unknown(self, name: str) -> str:
        names = sorted(self._entries)
        close = closest_name(name, names)
        hint = f" Did you mean {close!r}?" if close else ""
        return f"Unknown controller {name!r}; registered: {', '.join(names)}.{hint}"

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        for ep in entry_points(group=ENTRY_POINT_GROUP):
            self._entries.setdefault(ep.name, ep.value)


def default_registry() -> ControllerRegistry:
    """A registry holding the paper's controllers and `composite` (beyond the paper)."""
    reg = ControllerRegistry()
    for name in BUILTIN_CONTROLLERS:  # each a factory of the same name in builtin
        reg.register(name, f"hydftc.controllers.builtin:{name}")
    return reg


registry = default_registry()
