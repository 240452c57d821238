"""Scenario elements: reference trajectory, disturbances and time profiles.

Shares its level with `faults` (a fault's time profile is a scenario profile, and the
disturbances carry the fault table). May import `core`, `compiler`, `model`, `actuators`
and `faults`.
"""

from hydftc.scenario.disturbances import (
    MATCHED_INTERPRETATIONS,
    Disturbances,
    external_force,
    matched_coupling,
    matched_disturbances,
)
from hydftc.scenario.profiles import PROFILE_CODES, SATURATED_EXPONENT, profile_value
from hydftc.scenario.reference import SinusoidReference, reference_at, reference_position

__all__ = [
    "MATCHED_INTERPRETATIONS",
    "PROFILE_CODES",
    "SATURATED_EXPONENT",
    "Disturbances",
    "SinusoidReference",
    "external_force",
    "matched_coupling",
    "matched_disturbances",
    "profile_value",
    "reference_at",
    "reference_position",
]
