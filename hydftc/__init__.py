"""hydftc: hydraulic manipulators and fault-tolerant controllers."""

import hydftc.compiler  # noqa: F401  (first: keys numba's disk cache on the package)
from hydftc.controllers import Controller, ControllerContext, registry
from hydftc.core.deprecation import renamed_attributes
from hydftc.core.errors import (
    ConfigError,
    HydftcError,
    ModelError,
    RecordError,
    RegistryError,
    SimulationError,
)
from hydftc.model import ActuatorSpec, Robot, load_robot
from hydftc.results.run_result import RunResult, load_run, simulate
from hydftc.simulation import build_scenario
from hydftc.simulation.config import load_config
from hydftc.version import __version__

__all__ = [
    "ActuatorSpec",
    "ConfigError",
    "Controller",
    "ControllerContext",
    "HydftcError",
    "ModelError",
    "RecordError",
    "RegistryError",
    "Robot",
    "RunResult",
    "SimulationError",
    "__version__",
    "build_scenario",
    "load_config",
    "load_run",
    "load_robot",
    "registry",
    "simulate",
]


#: Deprecated names of the package root (PEP 562), warned when used.
__getattr__ = renamed_attributes(__name__, {"LoadedRun": "hydftc:RunResult"})
