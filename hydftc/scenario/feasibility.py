"""Whether the hydraulics can follow a reference: checked along its whole duration before a run.

Three limits, each failure one line naming the joint, the time and the limit:

* the joint velocity limits of the URDF (``<limit velocity=...>``; 0 or absent: none), at every
  sample of the run;
* what each valve can deliver: at full opening the inflow is at most
  k_q k_u u_max sqrt(Ps - Pr) (the whole supply drop across the metering edge), which over
  the inflow chamber's area (A1 extending, A2 retracting) is the fastest actuator speed; the
  reference's actuator speed J_v(q_d) q_d' must stay within it (docs/assumptions.md A141);
* the conditioning of the actuator Jacobian J_a(q_d): the inverse condition number of its
  row-normalised form must stay >= `hydftc.model.robot.MIN_JACOBIAN_RCOND`, as at load.

The pose-dependent limits are checked at most `FEASIBILITY_POSES` evenly spaced samples of the
run (each pose costs one kinematics pass, about 0.4 ms).
"""

from __future__ import annotations

import math

import numpy as np

from hydftc.actuators.parameters import ActuatorArrays
from hydftc.core.errors import ConfigError
from hydftc.model.robot import MIN_JACOBIAN_RCOND, Robot, row_normalised_rcond
from hydftc.scenario.reference import Reference, sampled

#: Most poses of a reference at which the valve speeds and J_a's conditioning are checked.
FEASIBILITY_POSES = 1000


def velocity_limits(robot: Robot) -> np.ndarray:
    """The URDF's joint velocity limits (n,) [rad/s] (inf where none is given)."""
    limits = np.asarray(robot.model.velocityLimit, dtype=float).copy()
    limits[~(limits > 0.0)] = math.inf
    return limits


def valve_speed_limits(act: ActuatorArrays) -> tuple[np.ndarray, np.ndarray]:
    """Fastest actuator speed per valve (n_v,) [m/s] (rotary: [rad/s]): (extending, retracting).

    Inflow at full opening across the whole supply drop, over the inflow chamber's area.
    """
    drop = np.sqrt(np.maximum(act.supply_pressure - act.return_pressure, 0.0))  # [sqrt(Pa)]
    extend = act.valve_gain * act.u_max * drop / act.area_cap
    retract = act.valve_gain * np.abs(act.u_min) * drop / act.area_rod
    return extend, retract


def check_joint_velocities(robot: Robot, t: np.ndarray, rate: np.ndarray, source: str) -> None:
    """|q_d'| within the URDF's velocity limits at every time of t (k,); rate (k, n) [rad/s]."""
    limits = velocity_limits(robot)
    over = np.abs(rate) > limits  # (k, n)
    for i, name in enumerate(robot.joint_names):
        if over[:, i].any():
            k = int(np.argmax(over[:, i]))
            raise ConfigError(
                f"{source}reference of joint '{name}' moves at {rate[k, i]:.4g} rad/s at "
                f"t = {t[k]:.6g} s; its velocity limit is {limits[i]:.4g} rad/s "
                f"({robot.path.name} <limit velocity>)")


def check_valves_and_conditioning(robot: Robot, act: ActuatorArrays, t: np.ndarray,
                                  q: np.ndarray, rate: np.ndarray, source: str) -> None:
    """Valve speeds and J_a's conditioning at the poses q (k, n) of times t (k,) [s].

    Raises:
        ConfigError: Naming the joint of the first failing valve (or the pose), the time and
            the limit.
    """
    extend, retract = valve_speed_limits(act)
    for k in range(t.size):
        speed = robot.valve_jacobian(q[k]) @ rate[k]  # (n_v,) [m/s]
        for v, spec in enumerate(robot.valve_actuators):
            limit = extend[v] if speed[v] >= 0.0 else retract[v]
            if abs(speed[v]) > limit:
                joint = robot.joint_names[spec.joint_index]
                way = "extending" if speed[v] >= 0.0 else "retracting"
                raise ConfigError(
                    f"{source}reference of joint '{joint}' needs {spec.name} {way} at "
                    f"{abs(speed[v]):.4g} m/s at t = {t[k]:.6g} s; its valve delivers at most "
                    f"{limit:.4g} m/s (full opening, Ps - Pr across the edge)")
        jac = robot.all_actuator_jacobian(q[k])  # (n_a, n)
        rcond = float(row_normalised_rcond(jac[None])[0])
        if not rcond >= MIN_JACOBIAN_RCOND:
            joint = robot.joint_names[weakest_joint(jac)]
            raise ConfigError(
                f"{source}reference of joint '{joint}' reaches a near-singular pose at "
                f"t = {t[k]:.6g} s (q = {np.round(q[k], 4).tolist()}): inverse condition "
                f"number {rcond:.3g} of the row-normalised J_a, allowed >= "
                f"{MIN_JACOBIAN_RCOND}")


def weakest_joint(jac: np.ndarray) -> int:
    """The joint whose motion J_a (m, n) sees least: largest entry of its last singular vector."""
    rows = jac / np.linalg.norm(jac, axis=1, keepdims=True)
    return int(np.argmax(np.abs(np.linalg.svd(rows)[2][-1])))


def check_feasible(reference: Reference, robot: Robot, act: ActuatorArrays, t: np.ndarray,
                   source: str) -> None:
    """Every limit of this module along the reference at the times t (k,) [s].

    Args:
        reference: The reference.
        robot: The robot (its URDF limits and kinematics).
        act: The valves' hydraulic parameters (`hydftc.actuators.actuator_arrays`).
        t: The run's samples (k,) [s], increasing.
        source: What starts each message (``"file.toml: "``; empty: nothing).
    """
    q, rate, _ = sampled(reference, t)
    check_joint_velocities(robot, t, rate, source)
    pick = np.unique(np.linspace(0, t.size - 1, min(t.size, FEASIBILITY_POSES)).astype(int))
    check_valves_and_conditioning(robot, act, t[pick], q[pick], rate[pick], source)
