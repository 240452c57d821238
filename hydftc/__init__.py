"""hydftc: hydraulic manipulators and fault-tolerant controllers."""

from hydftc.errors import ConfigError, HydftcError, ModelError, RegistryError, SimulationError

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "HydftcError",
    "ModelError",
    "RegistryError",
    "SimulationError",
    "__version__",
]
