"""Readable reference derivative: Pinocchio for the rigid bodies, the same hydraulics kernels.

It is the oracle for the compiled `plant_derivative` and the plant of the reference backend.
"""

from __future__ import annotations

import numpy as np

from hydftc.actuators.hydraulics import smooth_friction
from hydftc.actuators.parameters import KIND_ROTARY
from hydftc.model.robot import Robot
from hydftc.plant.dynamics import chamber_pressure_rates
from hydftc.plant.parameters import PlantParams, PlantWorkspace
from hydftc.scenario.disturbances import external_force


def reference_derivative(
    robot: Robot, params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray,
    u: np.ndarray,
) -> np.ndarray:
    """dx/dt (4n,) of the plant computed with Pinocchio through the Robot API.

    Args:
        robot: The loaded robot (its Pinocchio model must match params.tree).
        params: Plant parameters (hydraulics, disturbances).
        work: Scratch arrays; work.length is overwritten (used by the pressure kernel).
        t: Time [s].
        x: State [q, v, P1, P2] (4n,).
        u: Valve voltages (n,) [V].
    """
    n = robot.n
    q, v, p1, p2 = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
    dist = params.disturbances
    jac = robot.actuator_jacobian(q)  # (n, n)
    # The plant's actuator coordinate is the joint angle itself for a rotary actuator (its
    # mid_length is the mid-range angle); Robot.cylinder_lengths measures it from mid-range.
    act = params.actuators
    work.length[:] = np.where(act.kind == KIND_ROTARY, q, robot.cylinder_lengths(q))
    c_dot = jac @ v
    force = np.empty(3)
    external_force(dist, t, force)
    ee_jacobian = robot.frame_jacobian(robot.end_effector, q)[:3]
    friction_joint = np.array([
        smooth_friction(v[j], dist.joint_viscous[j], dist.joint_coulomb[j],
                        dist.joint_velocity_scale) for j in range(n)
    ])
    friction_act = np.array([
        smooth_friction(c_dot[i], dist.actuator_viscous[i], dist.actuator_coulomb[i],
                        dist.actuator_velocity_scale) for i in range(n)
    ])
    piston = act.area_cap * p1 - act.area_rod * p2 - friction_act
    tau = (jac.T @ piston + ee_jacobian.T @ force - friction_joint
           - robot.coriolis(q, v) - robot.gravity(q))
    rates = np.array([
        chamber_pressure_rates(params, work, i, t, p1[i], p2[i], c_dot[i], u[i])
        for i in range(n)
    ])
    qdd = np.linalg.solve(robot.mass_matrix(q), tau)
    return np.concatenate([v, qdd, rates[:, 0], rates[:, 1]])
