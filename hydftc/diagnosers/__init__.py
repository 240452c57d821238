"""Diagnosers: which fault of the catalogue acts, where, and how large, from measurements.

Owns the diagnoser interface (`Measurements` in, `Alarm`s out, `Diagnoser` with its validated
parameters), the registry, the structured residuals of the valve-controlled manipulator, the
hypothesis bank, the isolating diagnoser `residual_bank`, the paper's detector as
`leakage_only`, and the structural isolability table (`isolability`).

May import the layers up to `estimators`, like `controllers` (same level): a diagnoser sees
what a controller sees (q, P1, P2, u, time, the robot's declared model), never the plant state,
its faults or its disturbances. Turning a recorded run into `Measurements` is the job of a
higher layer (`hydftc.analysis.diagnosis`).
"""

from hydftc.diagnosers.base import (
    UNKNOWN,
    Alarm,
    Diagnoser,
    Measurements,
    check_measurements,
    check_parameters,
)
from hydftc.diagnosers.registry import DiagnoserRegistry, default_registry, registry

__all__ = [
    "UNKNOWN",
    "Alarm",
    "Diagnoser",
    "DiagnoserRegistry",
    "Measurements",
    "check_measurements",
    "check_parameters",
    "default_registry",
    "registry",
]
