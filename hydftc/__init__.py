"""hydftc: hydraulic manipulators and fault-tolerant controllers."""

from hydftc.config import load_config
from hydftc.controllers import Controller, ControllerContext, registry
from hydftc.errors import ConfigError, HydftcError, ModelError, RegistryError, SimulationError
from hydftc.model import ActuatorSpec, Robot, load_robot
from hydftc.simulation import RunResult, build_scenario, simulate

__version__ = "0.1.0"

__all__ = [
    "ActuatorSpec",
    "ConfigError",
    "Controller",
    "ControllerContext",
    "HydftcError",
    "ModelError",
    "RegistryError",
    "Robot",
    "RunResult",
    "SimulationError",
    "__version__",
    "build_scenario",
    "load_config",
    "load_robot",
    "registry",
    "simulate",
]
