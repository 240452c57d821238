"""Differential inverse kinematics of a frame's position with pink (docs/assumptions.md A170-A173).

`solve_positions` turns world-frame points of one frame into joint positions: for each point in
turn, pink's quadratic program (`pink.solve_ik`, the QP solver daqp) takes Levenberg-Marquardt
damped steps of a position-only task (`PositionTask`), warm-started at the previous point's
solution, while `pink.limits.ConfigurationLimit` keeps every bounded joint inside its URDF limits.
A weak posture task towards the start pose fixes the redundant directions of a robot with more
joints than the task has coordinates (the excavator's bucket angle, A171).

The task has three coordinates whatever the robot: on a robot with fewer joints (the 2-DOF HyQ leg
moves its foot in its x-z plane) the position Jacobian has rank 2 at most and the step is the
damped least-squares one, so the error across the plane of motion stays and is what the residual
reports (A172). pink is imported with this module only (`hydftc.scenario.task` imports it when
it solves), so that ``import hydftc`` stays free of it and of the QP solver.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pink
import pinocchio as pin
from pink.limits import ConfigurationLimit
from pink.tasks import PostureTask, Task

from hydftc.core.errors import ConfigError
from hydftc.model.robot import Robot

QP_SOLVER = "daqp"
"""The QP solver pink calls (a dependency of hydftc; qpsolvers' name for it)."""


@dataclass(frozen=True)
class IkSettings:
    """Settings of the differential IK (docs/assumptions.md A170-A173).

    Attributes:
        max_iterations: Most QP steps taken towards one point.
        convergence: Position error [m] below which a point is solved.
        lm_damping: pink's Levenberg-Marquardt damping of the position task (unitless scale of
            mu = lm_damping ||e||^2 [m^2], added to J^T J): bounds the step towards an
            unreachable point and at a singular pose.
        damping: Tikhonov damping [m^2/rad^2] added to the QP's Hessian everywhere.
        posture_cost: Cost of the posture task towards the start pose [m/rad]: fixes the
            redundant directions; small, so that its pull moves a solved point by about
            posture_cost^2 |q - q_start| [m] at most.
        limit_gain: pink's configuration-limit gain in (0, 1]: the share of the distance to a
            joint limit one step may take.
        stall_step: Step norm [rad] below which the iterations towards a point stop before
            converging (at a joint limit, or at the closest pose to a point out of reach).
    """

    max_iterations: int = 200
    convergence: float = 1e-9
    lm_damping: float = 1e-3
    damping: float = 1e-10
    posture_cost: float = 1e-3
    limit_gain: float = 0.5
    stall_step: float = 1e-12

    def __post_init__(self) -> None:
        """Check every setting (ConfigError naming the setting, its value and the range)."""
        checks = {
            "max_iterations": (self.max_iterations >= 1, ">= 1"),
            "convergence": (self.convergence > 0.0, "> 0 m"),
            "lm_damping": (self.lm_damping >= 0.0, ">= 0"),
            "damping": (self.damping > 0.0, "> 0 m^2/rad^2"),
            "posture_cost": (self.posture_cost >= 0.0, ">= 0 m/rad"),
            "limit_gain": (0.0 < self.limit_gain <= 1.0, "in (0, 1]"),
            "stall_step": (self.stall_step > 0.0, "> 0 rad"),
        }
        for name, (ok, allowed) in checks.items():
            if not ok:
                raise ConfigError(f"IkSettings.{name} = {getattr(self, name)!r}; allowed {allowed}")


class IkSolution(NamedTuple):
    """Joint positions reaching a sequence of points, and how close they came.

    Attributes:
        q: Joint positions, hydftc's coordinates (one angle per continuous joint, unwrapped
            along the points) (N, n) [rad] (prismatic: [m]).
        residual: Distance from the frame to its point at q (N,) [m].
        iterations: QP steps taken per point (N,).
    """

    q: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray


class PositionTask(Task):
    """pink task on the world position of a frame's origin: e(q) = p(q) - p_target (3,) [m].

    Its Jacobian is the linear part of the frame Jacobian in LOCAL_WORLD_ALIGNED axes (3, nv)
    [m/rad]; pink's objective is || J dq + e ||^2 weighted by the cost, with the
    Levenberg-Marquardt term lm_damping ||e||^2 added to the Hessian.
    """

    def __init__(self, frame_id: int, lm_damping: float) -> None:
        """A task on frame `frame_id` of the model; its target is set by `set_target`."""
        super().__init__(cost=1.0, gain=1.0, lm_damping=lm_damping)
        self.frame_id = frame_id
        self.target = np.zeros(3)  # (3,) [m]

    def set_target(self, point: np.ndarray) -> None:
        """The world position [m] the frame's origin should reach (3,)."""
        self.target = np.array(point, dtype=float)

    def position(self, configuration: pink.Configuration) -> np.ndarray:
        """The frame's world position (3,) [m] at the configuration."""
        return configuration.data.oMf[self.frame_id].translation

    def compute_error(self, configuration: pink.Configuration) -> np.ndarray:
        """e(q) = p(q) - p_target (3,) [m]."""
        return self.position(configuration) - self.target

    def compute_jacobian(self, configuration: pink.Configuration) -> np.ndarray:
        """de/dq (3, nv) [m/rad]: the frame's linear Jacobian in world axes."""
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return pin.getFrameJacobian(configuration.model, configuration.data, self.frame_id,
                                    frame)[:3]

    def __repr__(self) -> str:
        """The task's frame id and target."""
        return f"PositionTask(frame_id={self.frame_id}, target={self.target.tolist()})"


def solve_positions(
    robot: Robot,
    frame: str,
    points: np.ndarray,
    start: np.ndarray,
    settings: IkSettings | None = None,
) -> IkSolution:
    """Joint positions bringing frame `frame` to each of `points` in turn.

    Args:
        robot: The robot (a copy of its Pinocchio model is used; the Robot is not touched).
        frame: Name of the frame whose origin follows the points.
        points: World positions (N, 3) [m].
        start: Joint positions the first point's iterations start from and the posture task
            pulls towards (n,) [rad] (prismatic: [m]); must lie within the joint limits.
        settings: The IK's settings (default `IkSettings()`).

    Returns:
        The joint positions, their residuals and iteration counts.

    Raises:
        ModelError: If the frame does not exist (the message lists the frames).
        ConfigError: If `start` is outside the joint limits, or `points` is not (N, 3).
    """
    settings = settings or IkSettings()
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or not np.isfinite(points).all():
        raise ConfigError(f"IK points must be finite rows of (x, y, z) [m]; got shape "
                          f"{points.shape}")
    frame_id = robot.frame_id(frame)
    q0 = robot.configuration(start)  # (nq,)
    _check_start(robot, np.asarray(start, dtype=float))
    model = robot.model.copy()  # pink caches its limits and tangent space on the model it gets
    configuration = pink.Configuration(model, model.createData(), q0)
    task = PositionTask(frame_id, settings.lm_damping)
    posture = PostureTask(cost=settings.posture_cost)
    posture.set_target(q0)
    limits = [ConfigurationLimit(model, settings.limit_gain)]
    count = len(points)
    q = np.empty((count, robot.n))  # (N, n)
    residual = np.empty(count)  # (N,) [m]
    iterations = np.zeros(count, dtype=np.int64)  # (N,)
    for k, point in enumerate(points):
        task.set_target(point)
        iterations[k] = _converge(configuration, task, posture, limits, settings)
        residual[k] = float(np.linalg.norm(task.compute_error(configuration)))
        q[k] = robot.joint_positions(configuration.q)
    turning = robot.continuous  # unwrapped from the start's angle, which may exceed pi
    angles = np.vstack([np.asarray(start, dtype=float)[turning], q[:, turning]])  # (N + 1, k)
    q[:, turning] = np.unwrap(angles, axis=0)[1:]
    return IkSolution(q, residual, iterations)


def _converge(configuration: pink.Configuration, task: PositionTask, posture: PostureTask,
              limits: list, settings: IkSettings) -> int:
    """QP steps towards the task's target; returns the number taken.

    First with the posture task (it picks the redundant directions) until the steps stall, then
    without it, so that its pull leaves no error in the directions the task controls (A171).
    """
    steps = 0
    phases = ([task, posture], [task]) if settings.posture_cost > 0.0 else ([task],)
    for tasks in phases:
        while steps < settings.max_iterations:
            if np.linalg.norm(task.compute_error(configuration)) < settings.convergence:
                return steps
            dq = pink.solve_ik(configuration, tasks, 1.0, QP_SOLVER, damping=settings.damping,
                               limits=limits)  # (nv,) [rad]: a step of dt = 1
            configuration.integrate_inplace(dq, 1.0)
            steps += 1
            if np.linalg.norm(dq) < settings.stall_step:  # at a limit, or as close as it gets
                break
    return steps


def _check_start(robot: Robot, start: np.ndarray) -> None:
    """The start pose lies within the joint limits (ConfigError naming the joint)."""
    for i, name in enumerate(robot.joint_names):
        if not robot.q_min[i] <= start[i] <= robot.q_max[i]:
            raise ConfigError(
                f"IK start pose: joint '{name}' = {start[i]:g} is outside its limits "
                f"[{robot.q_min[i]:g}, {robot.q_max[i]:g}]"
            )
