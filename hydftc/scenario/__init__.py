"""Scenario elements: reference trajectory, disturbances and time profiles.

Shares its level with `faults` (a fault's time profile is a scenario profile, and the
disturbances carry the fault table). May import `core`, `compiler`, `model`, `actuators`
and `faults`.
"""

from hydftc.core.deprecation import renamed_attributes
from hydftc.scenario.disturbances import (
    MATCHED_INTERPRETATIONS,
    Disturbances,
    external_force,
    matched_coupling,
    matched_disturbances,
)
from hydftc.scenario.profiles import PROFILE_CODES, SATURATED_EXPONENT, profile_value
from hydftc.scenario.reference import (
    Reference,
    reference_at,
    reference_position,
    sampled,
    sinusoid,
)
from hydftc.scenario.reference_kinds import reference_kinds

__all__ = [
    "MATCHED_INTERPRETATIONS",
    "PROFILE_CODES",
    "SATURATED_EXPONENT",
    "Disturbances",
    "Reference",
    "external_force",
    "matched_coupling",
    "matched_disturbances",
    "profile_value",
    "reference_at",
    "reference_kinds",
    "reference_position",
    "sampled",
    "sinusoid",
]

# Deprecated in 0.2.0: a sinusoid is one kind of `Reference`.
__getattr__ = renamed_attributes(
    __name__, {"SinusoidReference": "hydftc.scenario.reference:sinusoid"})
