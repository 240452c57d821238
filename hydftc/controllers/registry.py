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

from hydftc.controllers.base import Controller, ControllerContext
from hydftc.controllers.names import ACCOMMODATING_CONTROLLERS, BUILTIN_CONTROLLERS
from hydftc.core.errors import RegistryError
from hydftc.core.registry import EntryPointRegistry

Factory = Callable[[ControllerContext], Controller]
ENTRY_POINT_GROUP = "hydftc.controllers"


class ControllerRegistry(EntryPointRegistry[Factory]):
    """Maps controller names to factories or to "module:attribute" entry points."""

    kind = "controller"
    group = ENTRY_POINT_GROUP

    def factory(self, name: str) -> Factory:
        """The factory registered under `name`, imported on first use.

        A name "module:attribute" that is not registered is imported as such (a `Law` or any
        factory in an importable module: ``--controller my_module:my_law``).
        """
        if ":" in name and name not in self._entries:
            self._entries[name] = name  # imported and checked by `entry`, as an entry point
        return self.entry(name)

    def make(self, name: str, context: ControllerContext) -> Controller:
        """Build the controller `name` for `context`."""
        controller = self.factory(name)(context)
        if not isinstance(controller, Controller):
            raise RegistryError(
                f"factory of controller {name!r} returned {type(controller).__name__}, "
                "not a hydftc.controllers.Controller"
            )
        return controller


def default_registry() -> ControllerRegistry:
    """A registry holding the paper's controllers, `composite` and `diagnose_accommodate`."""
    reg = ControllerRegistry()
    for name in BUILTIN_CONTROLLERS:  # each a factory of the same name in builtin
        reg.register(name, f"hydftc.controllers.builtin:{name}")
    for name, address in ACCOMMODATING_CONTROLLERS.items():
        reg.register(name, address)
    return reg


registry = default_registry()
