"""Controllers: the backstepping FTC law, its three configurations and the registry.

May import the layers up to `estimators`; a controller sees measurements, never the plant state.
"""

from hydftc.controllers.backstepping import (
    SWITCH_ALWAYS,
    SWITCH_COMPOSITE,
    SWITCH_NEVER,
    SWITCH_ON_DETECTION,
    BacksteppingParams,
    BacksteppingState,
    backstepping_step,
)
from hydftc.controllers.base import Controller, ControllerContext, Estimates
from hydftc.controllers.builtin import BacksteppingController
from hydftc.controllers.conformance import ConformanceError, check_controller
from hydftc.controllers.kernel import CONTROLLER_SIGNATURE, ControllerKernel, call_kernel
from hydftc.controllers.registry import ControllerRegistry, default_registry, registry

__all__ = [
    "CONTROLLER_SIGNATURE",
    "SWITCH_ALWAYS",
    "SWITCH_COMPOSITE",
    "SWITCH_NEVER",
    "SWITCH_ON_DETECTION",
    "BacksteppingController",
    "BacksteppingParams",
    "BacksteppingState",
    "ConformanceError",
    "Controller",
    "ControllerContext",
    "ControllerKernel",
    "ControllerRegistry",
    "Estimates",
    "backstepping_step",
    "call_kernel",
    "check_controller",
    "default_registry",
    "registry",
]
