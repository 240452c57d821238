"""Scenario elements: reference trajectory, disturbances, contacts, time profiles, tasks.

A task (`hydftc.scenario.task`) is a frame's path turned into a joint trajectory by inverse
kinematics (`hydftc.scenario.ik`, with pink, imported only when a task is solved).

Shares its level with `faults` (a fault's time profile is a scenario profile, and the
disturbances carry the fault table). May import `core`, `compiler`, `model`, `actuators`
and `faults`.
"""

from hydftc.core.deprecation import renamed_attributes
from hydftc.scenario.contact import (
    CONTACT_KINDS,
    Contacts,
    contact_force,
    contact_kinds,
    make_contacts,
    no_contacts,
)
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
from hydftc.scenario.task import (
    JointTrajectory,
    UnreachablePointError,
    WorkspacePath,
    default_start,
    solve_task,
)

__all__ = [
    "CONTACT_KINDS",
    "MATCHED_INTERPRETATIONS",
    "PROFILE_CODES",
    "SATURATED_EXPONENT",
    "Contacts",
    "Disturbances",
    "JointTrajectory",
    "Reference",
    "UnreachablePointError",
    "WorkspacePath",
    "default_start",
    "contact_force",
    "contact_kinds",
    "external_force",
    "make_contacts",
    "matched_coupling",
    "matched_disturbances",
    "no_contacts",
    "profile_value",
    "reference_at",
    "reference_kinds",
    "reference_position",
    "sampled",
    "sinusoid",
    "solve_task",
]

# Deprecated in 0.2.0: a sinusoid is one kind of `Reference`.
__getattr__ = renamed_attributes(
    __name__, {"SinusoidReference": "hydftc.scenario.reference:sinusoid"})
