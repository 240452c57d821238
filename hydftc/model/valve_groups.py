"""Valve groups: the actuators of one joint that share one valve (twin cylinders).

An actuator whose ``<hydftc:actuator>`` has ``valve="<group>"`` belongs to that valve group. The
members of a group sit on one joint, are of one type and share one valve (declared by exactly one
of them), one supply and one oil; their chambers are joined by short lines, which the model
takes as stiff (docs/assumptions.md A100): the group has one pressure pair, its chamber volumes
are the sums of its members', its flow balance the sum of their displacement flows, and each
member pushes its own pins with A1_k P1 - A2_k P2. An actuator without the attribute has a valve
of its own, also beside other valves on its joint (a valve each, docs/assumptions.md A101).
Sizes: n joints, n_a actuators, n_v valves, n <= n_v <= n_a.

The controller sees one *virtual actuator* per valve (`ValveGroups.valves`): for a one-member
valve the member itself, for a group its `equivalent_actuator`, whose areas, volumes, leakage
and friction are the members' sums and whose coordinate is the A1-weighted mean of theirs
(`ValveGroups.weight`): its row of J_v is sum_k A1_k J_a,k / sum_k A1_k, the equal force share
of identical cylinders.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, NamedTuple

from hydftc.core.errors import ModelError
from hydftc.model.annotations import ActuatorSpec, ParsedActuator

VALVE_FIELDS = ("flow_gain", "spool_gain", "u_min", "u_max")
"""ActuatorSpec fields a group's members take from the one ``<hydftc:valve>`` of the group."""

SHARED = {"supply": (("pressure", "supply_pressure", "Pa"),
                     ("return_pressure", "return_pressure", "Pa")),
          "fluid": (("bulk_modulus", "bulk_modulus", "Pa"),)}
"""Element -> (attribute, ActuatorSpec field, unit) the members of a group must agree on."""

_SUMMED = ("area_cap", "area_rod", "volume_cap", "volume_rod", "leakage_nominal",
           "viscous_friction", "coulomb_friction")
_AREA_WEIGHTED = ("stroke", "retracted_length", "mid_length")

class ValveGroups(NamedTuple):
    """The valves of a robot and the actuators each drives.

    Attributes:
        valves: One ActuatorSpec per valve, in joint order (n_v,), a joint's valves in file
            order: the actuator itself for a valve of its own, `equivalent_actuator` for a group.
        valve_of: Valve index of each actuator (n_a,).
        members: Actuator indices of each valve (n_v,), in file order.
        weight: A1_k / sum of the A1 of its valve's members, per actuator (n_a,) [-] (1.0 for a
            valve of its own): the virtual actuator's coordinate is sum_k weight_k c_k.
    """

    valves: tuple[ActuatorSpec, ...]
    valve_of: tuple[int, ...]
    members: tuple[tuple[int, ...], ...]
    weight: tuple[float, ...]

    def labels(self, actuators: Sequence[ActuatorSpec]) -> tuple[str, ...]:
        """Per valve, its name and, for a group, its members: 'boom_valve (left, right)'."""
        return tuple(
            valve.name if len(group) == 1
            else f"{valve.name} ({', '.join(actuators[k].name for k in group)})"
            for valve, group in zip(self.valves, self.members, strict=True)
        )


def resolve_valves(parsed: Sequence[ParsedActuator], source: str) -> tuple[ActuatorSpec, ...]:
    """Check the valve groups and give each member the group's valve.

    Args:
        parsed: The parsed actuators, ordered by joint index.
        source: File name for error messages.

    Returns:
        The actuators' specs, in the same order, every valve field filled in.

    Raises:
        ModelError: A group declares no or two ``<hydftc:valve>``, spans two joints, mixes
            actuator types or supplies, or is named like an actuator.
    """
    groups: dict[str, list[ParsedActuator]] = {}
    for actuator in parsed:
        if actuator.spec.valve is not None:
            groups.setdefault(actuator.spec.valve, []).append(actuator)
    names = {actuator.spec.name for actuator in parsed}
    filled: dict[str, ActuatorSpec] = {}
    for group, members in groups.items():
        declared = _check_group(group, members, names)
        valve = {field: getattr(declared.spec, field) for field in VALVE_FIELDS}
        filled.update({m.spec.name: dataclasses.replace(m.spec, **valve) for m in members})
    return tuple(filled.get(a.spec.name, a.spec) for a in parsed)


def _check_group(group: str, members: list[ParsedActuator], names: set[str]) -> ParsedActuator:
    """One group's checks; returns the member that declares its valve."""
    first = members[0]
    if group in names and not (len(members) == 1 and first.spec.name == group):
        raise ModelError(f"{first.where}: attribute 'valve' = '{group}' is the name of an "
                         "actuator; allowed: a valve group name no actuator has")
    for member in members[1:]:
        _check_member(group, first, member)
    declared = [m for m in members if "valve" in m.children]
    if not declared:
        listed = ", ".join(m.spec.name for m in members)
        raise ModelError(f"{first.where}: attribute 'valve' = '{group}' names a valve group "
                         f"({listed}) with no <hydftc:valve>; allowed: exactly one "
                         "<hydftc:valve>, on one of its actuators")
    if len(declared) > 1:
        second = declared[1]
        raise ModelError(f"{second.children['valve'].where}: a second <hydftc:valve> in valve "
                         f"group '{group}' (declared on actuator '{declared[0].spec.name}'); "
                         "allowed: one <hydftc:valve> per valve group, or attribute 'valve' "
                         "left out for a valve of its own")
    return declared[0]


def _check_member(group: str, first: ParsedActuator, member: ParsedActuator) -> None:
    """A member must drive the first member's joint, be of its type and share its supply."""
    spec, ref = member.spec, first.spec
    if spec.joint != ref.joint:
        raise ModelError(f"{member.where}: attribute 'valve' = '{group}' joins actuator "
                         f"'{ref.name}' on joint '{ref.joint}' from joint '{spec.joint}'; "
                         "allowed: actuators of one joint (a valve group drives one joint)")
    if spec.kind != ref.kind:
        raise ModelError(f"{member.where}: attribute 'type' = '{spec.kind}' in valve group "
                         f"'{group}' of type '{ref.kind}' (actuator '{ref.name}'); allowed: "
                         "one type per valve group")
    for element, attributes in SHARED.items():
        for attribute, field, unit in attributes:
            value, shared = getattr(spec, field), getattr(ref, field)
            if value != shared:
                raise member.children[element].fail(
                    attribute, value, unit,
                    f"{shared} {unit}, the value of actuator '{ref.name}' (one valve group has "
                    f"one supply and one oil)",
                )


def valve_groups(specs: Sequence[ActuatorSpec]) -> ValveGroups:
    """The valves of resolved, joint-ordered actuator specs (`resolve_valves`)."""
    keys: list[str] = []  # one per valve: the group name, or the actuator's own name
    for spec in specs:
        key = spec.name if spec.valve is None else spec.valve
        if key not in keys:
            keys.append(key)
    members = tuple(
        tuple(k for k, s in enumerate(specs) if (s.name if s.valve is None else s.valve) == key)
        for key in keys
    )
    valve_of = [0] * len(specs)
    weight = [1.0] * len(specs)
    valves = []
    for v, (key, group) in enumerate(zip(keys, members, strict=True)):
        total = sum(specs[k].area_cap for k in group)
        for k in group:
            valve_of[k] = v
            if len(group) > 1:
                weight[k] = specs[k].area_cap / total
        valves.append(specs[group[0]] if len(group) == 1
                      else equivalent_actuator(key, [specs[k] for k in group]))
    return ValveGroups(tuple(valves), tuple(valve_of), members, tuple(weight))


def equivalent_actuator(name: str, members: Sequence[ActuatorSpec]) -> ActuatorSpec:
    """The virtual actuator of a valve group, as the controller sees it.

    Areas, dead volumes, nominal leakage and frictions are the members' sums (one pressure pair
    acts on every piston); the stroke, its retracted end and its middle the A1-weighted means of
    the members' (the coordinate of the virtual actuator is the A1-weighted mean of theirs, so
    its cap volume V01 + A1 (c - c_mid) is the sum of theirs exactly). Exact for the rod side too
    when the members have one area ratio A2 / A1 (identical cylinders). No pins (its coordinate
    comes from its members'), no end stops of its own (the members have theirs).
    """
    first = members[0]
    total = sum(m.area_cap for m in members)
    # Any: the fields are named at run time, so their per-field types are out of mypy's reach.
    combined: dict[str, Any] = {field: sum(getattr(m, field) for m in members)
                                for field in _SUMMED}
    combined.update({field: sum(m.area_cap * getattr(m, field) for m in members) / total
                     for field in _AREA_WEIGHTED})
    return dataclasses.replace(
        first, name=name, base_frame=None, rod_frame=None, bore=None, rod=None, linkage=None,
        end_stop_stiffness=0.0, end_stop_damping=0.0, **combined,
    )
