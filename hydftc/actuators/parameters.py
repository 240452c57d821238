"""Actuator parameters packed as arrays for the compiled hot path."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from hydftc.actuators.end_stop import end_stop_parameters
from hydftc.model.annotations import ROTATING_KINDS, ActuatorSpec
from hydftc.model.linkage import LINKAGE_SIZE, FourBar
from hydftc.model.robot import Robot

KIND_CYLINDER = 0
KIND_ROTARY = 1
KIND_LINKAGE = 2


class ActuatorArrays(NamedTuple):
    """Per-actuator hydraulic parameters, one entry per actuator (shape (m,) unless stated).

    One layout for the valves (`actuator_arrays`, m = n_v: what the controller sees, and the
    plant's valve fields) and for the cylinders (`cylinder_arrays`, m = n_a: the plant's pins,
    chambers and end stops).

    Attributes:
        kind: 0 cylinder (c = pin-to-pin length), 1 rotary or motor (c = joint coordinate),
            2 cylinder through a four-bar (c = base-to-linkage-pin length,
            `hydftc.model.linkage`).
        area_cap: Cap-side piston area A1 [m^2] (rotary: displacement [m^3/rad]).
        area_rod: Rod-side annulus area A2 [m^2] (rotary: displacement [m^3/rad]).
        mid_length: Actuator coordinate at mid-stroke [m] (rotary: mid-range angle [rad]).
        volume_cap: Chamber-1 volume V01 at mid-stroke [m^3].
        volume_rod: Chamber-2 volume V02 at mid-stroke [m^3].
        valve_gain: Product k_q k_u of flow and spool gains [m^3/(s V sqrt(Pa))].
        u_min: Lower valve voltage limit [V].
        u_max: Upper valve voltage limit [V].
        supply_pressure: Supply pressure Ps [Pa].
        return_pressure: Return pressure Pr [Pa].
        bulk_modulus: Effective bulk modulus beta_e [Pa].
        leakage_nominal: Known laminar leakage coefficient C0 [m^3/(s Pa)].
        viscous_friction: Actuator viscous friction D_v [N s/m].
        coulomb_friction: Actuator Coulomb friction D_C [N].
        stroke_min: Retracted end of the stroke, in the plant's coordinate [m] (rotary: q_min
            [rad]).
        stroke_max: Extended end of the stroke [m] (rotary: q_max [rad]); a motor on a
            continuous joint has -inf and +inf (and no end-stop stiffness or damping).
        end_stop_stiffness: End-stop contact stiffness [N/m] (rotary: [N m/rad]).
        end_stop_damping: End-stop contact damping [N s/m] (rotary: [N m s/rad]).
        linkage: Four-bar constants of each KIND_LINKAGE actuator (`FourBar.vector`), zeros
            for the others (n, LINKAGE_SIZE) [m, -].
        volume_gain: 1 where the chamber volumes follow c (cylinders, rotary vane actuators), 0
            for a hydraulic motor (constant volumes) [-].
        joint: Index of the joint each actuator drives (int64).
    """

    kind: np.ndarray
    area_cap: np.ndarray
    area_rod: np.ndarray
    mid_length: np.ndarray
    volume_cap: np.ndarray
    volume_rod: np.ndarray
    valve_gain: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    supply_pressure: np.ndarray
    return_pressure: np.ndarray
    bulk_modulus: np.ndarray
    leakage_nominal: np.ndarray
    viscous_friction: np.ndarray
    coulomb_friction: np.ndarray
    stroke_min: np.ndarray
    stroke_max: np.ndarray
    end_stop_stiffness: np.ndarray
    end_stop_damping: np.ndarray
    linkage: np.ndarray
    volume_gain: np.ndarray
    joint: np.ndarray


def _kinds(specs: Sequence[ActuatorSpec], bars: Sequence[FourBar | None]) -> np.ndarray:
    """KIND_* of each actuator (m,) int64."""
    return np.array([
        KIND_ROTARY if spec.kind in ROTATING_KINDS else KIND_LINKAGE if bar is not None
        else KIND_CYLINDER for spec, bar in zip(specs, bars, strict=True)
    ], dtype=np.int64)  # fmt: skip


def _linkage_constants(bars: Sequence[FourBar | None]) -> np.ndarray:
    """The four-bar constants of every actuator (m, LINKAGE_SIZE); zeros without a linkage."""
    out = np.zeros((len(bars), LINKAGE_SIZE))
    for i, bar in enumerate(bars):
        if bar is not None:
            out[i] = bar.vector()
    return out


def actuator_arrays(
    robot: Robot,
    bulk_modulus_scale: float = 1.0,
    valve_gain_scale: float = 1.0,
) -> ActuatorArrays:
    """Pack the robot's valves (its virtual actuators, `Robot.valve_actuators`) into arrays.

    Args:
        robot: The loaded robot; its actuators are ordered by joint index.
        bulk_modulus_scale: Factor applied to every bulk modulus [-] (plant mismatch).
        valve_gain_scale: Factor applied to every valve gain k_q k_u [-] (plant mismatch).

    Returns:
        The parameters as float64 arrays (kind as int64), one entry per valve (n_v,).
    """
    bars = [robot.four_bars[group[0]] if len(group) == 1 else None
            for group in robot.valve_groups.members]
    return _packed(robot, robot.valve_actuators, bars, bulk_modulus_scale, valve_gain_scale)


def cylinder_arrays(robot: Robot) -> ActuatorArrays:
    """Pack every actuator of the robot (`Robot.all_actuators`, n_a entries) into arrays.

    The plant's pins, chambers, frictions and end stops are per cylinder; its valve fields
    (gains, supply, oil) are the valves' (`actuator_arrays`), which the plant reads instead.
    """
    return _packed(robot, robot.all_actuators, robot.four_bars)


def _packed(
    robot: Robot, specs: Sequence[ActuatorSpec], bars: Sequence[FourBar | None],
    bulk_modulus_scale: float = 1.0, valve_gain_scale: float = 1.0,
) -> ActuatorArrays:
    """ActuatorArrays of `specs` (m,), each on the joint of its joint_index."""

    def column(name: str) -> np.ndarray:
        return np.array([float(getattr(spec, name)) for spec in specs])

    joints = np.array([spec.joint_index for spec in specs], dtype=np.int64)  # (m,)
    rotary = np.array([spec.kind in ROTATING_KINDS for spec in specs])
    # A rotary actuator's coordinate is c = q itself in the plant; its mid-stroke is mid-range.
    # (0 on a continuous joint, whose stroke ends are -inf and +inf: no end stops)
    mid_range = 0.5 * (np.asarray(robot.range_min) + np.asarray(robot.range_max))[joints]
    # (a rotary's stroke ends are its joint limits; 0 here keeps -inf + inf out of a continuous one)
    retracted = np.where(rotary, 0.0, column("retracted_length"))  # (m,)
    # Contiguous columns: a strided view (a row of the transpose) has another numba type than
    # an array of length 1, so the loop would compile twice (once for one-joint robots).
    stops = np.array([end_stop_parameters(spec) for spec in specs]).reshape(-1, 2)  # (m, 2)
    stiffness, damping = np.ascontiguousarray(stops[:, 0]), np.ascontiguousarray(stops[:, 1])
    return ActuatorArrays(
        kind=_kinds(specs, bars),
        area_cap=column("area_cap"),
        area_rod=column("area_rod"),
        mid_length=np.where(rotary, mid_range, column("mid_length")),
        volume_cap=column("volume_cap"),
        volume_rod=column("volume_rod"),
        valve_gain=column("flow_gain") * column("spool_gain") * valve_gain_scale,
        u_min=column("u_min"),
        u_max=column("u_max"),
        supply_pressure=column("supply_pressure"),
        return_pressure=column("return_pressure"),
        bulk_modulus=column("bulk_modulus") * bulk_modulus_scale,
        leakage_nominal=column("leakage_nominal"),
        viscous_friction=column("viscous_friction"),
        coulomb_friction=column("coulomb_friction"),
        stroke_min=np.where(rotary, np.asarray(robot.q_min)[joints], retracted),
        stroke_max=np.where(rotary, np.asarray(robot.q_max)[joints], retracted + column("stroke")),
        end_stop_stiffness=stiffness,
        end_stop_damping=damping,
        linkage=_linkage_constants(bars),
        volume_gain=np.array([0.0 if spec.kind == "motor" else 1.0 for spec in specs]),
        joint=joints,
    )
