"""Controllers: the compiled-controller interface, the backstepping FTC law and its variants.

May import the layers up to `estimators`; a controller sees measurements, never the plant state.
A new controller is one module and one registration (docs/recipes/controller.md).
"""

from hydftc.controllers.backstepping import (
    SWITCH_ALWAYS,
    SWITCH_COMPOSITE,
    SWITCH_NEVER,
    SWITCH_ON_DETECTION,
    BacksteppingLaw,
    BacksteppingParams,
    BacksteppingState,
    backstepping_step,
)
from hydftc.controllers.base import Controller, ControllerContext, Estimates
from hydftc.controllers.builtin import VARIANTS, BacksteppingController, Variant
from hydftc.controllers.conformance import ConformanceError, check_controller
from hydftc.controllers.interface import Field, Layout
from hydftc.controllers.kernel import (
    CONTROLLER_SIGNATURE,
    LAW_SIGNATURE,
    ControllerKernel,
    KernelLaw,
    call_kernel,
)
from hydftc.controllers.law import CONSTANTS, Law, LawController, law
from hydftc.controllers.names import BUILTIN_CONTROLLERS, CANDIDATE, PAPER_CONTROLLERS
from hydftc.controllers.registry import ControllerRegistry, default_registry, registry

__all__ = [
    "BUILTIN_CONTROLLERS",
    "CANDIDATE",
    "CONSTANTS",
    "CONTROLLER_SIGNATURE",
    "LAW_SIGNATURE",
    "PAPER_CONTROLLERS",
    "SWITCH_ALWAYS",
    "SWITCH_COMPOSITE",
    "SWITCH_NEVER",
    "SWITCH_ON_DETECTION",
    "VARIANTS",
    "BacksteppingController",
    "BacksteppingLaw",
    "BacksteppingParams",
    "BacksteppingState",
    "ConformanceError",
    "Controller",
    "ControllerContext",
    "ControllerKernel",
    "ControllerRegistry",
    "Estimates",
    "Field",
    "KernelLaw",
    "Law",
    "LawController",
    "Layout",
    "Variant",
    "backstepping_step",
    "call_kernel",
    "check_controller",
    "default_registry",
    "law",
    "registry",
]
