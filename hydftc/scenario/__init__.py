"""Scenario elements: reference trajectory, disturbances, contacts, time profiles, tasks.

A task (`hydftc.scenario.task`) is a frame's path turned into a joint trajectory by inverse
kinematics (`hydftc.scenario.ik`, with pink, imported only when a task is solved).

Shares its level with `faults` (a fault's time profile is a scenario profile, and the
disturbances carry the fault table). May import `core`, `compiler`, `model`, `actuators`
and `faults`.
"""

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
from hydftc.scenario.reference import SinusoidReference, reference_at, reference_position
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
    "SinusoidReference",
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
    "reference_position",
    "solve_task",
]
