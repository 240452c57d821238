"""Tasks in the workspace: a frame's path with timing -> a joint trajectory by inverse kinematics.

A `WorkspacePath` is what a user writes: points of a frame's origin in the world frame [m] at
increasing times [s], the tolerance on the IK residual [m] and, optionally, a sample period at
which the path is interpolated linearly between its points before the IK (so that the frame
follows the straight segments, not only their ends). `solve_task` solves the IK at every
sample (`hydftc.scenario.ik`, with pink) and returns a `JointTrajectory`: times, q (N, n) by
joint name and the residual per sample; a sample whose residual exceeds the tolerance is out of
reach, one line naming the file, the point and its time, the residual and the tolerance.

The trajectory's `table_text` is the CSV a ``table`` reference reads: a ``time`` column [s] and
one column per joint by joint name [rad] (prismatic: [m]), continuous joints unwrapped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.model.robot import Robot

if TYPE_CHECKING:
    from hydftc.scenario.ik import IkSettings

TIME_COLUMN = "time"
"""Name of the time column of a joint-trajectory table [s]."""
SAMPLE_MERGE = 1e-6
"""A sample closer to a path point than this share of the sample period is the point itself
(0.05 s written in a CSV and 3 x 0.01 + ... differ by round-off)."""
TABLE_DIGITS = 12
"""Significant digits of the values in a joint-trajectory table (about 1e-12 relative)."""


class PathSamples(NamedTuple):
    """The samples of a path the IK solves.

    Attributes:
        times: Sample times (N_s,) [s].
        points: World positions of the frame's origin (N_s, 3) [m].
        point_index: Per sample, the index of the path point at or before it (N_s,).
    """

    times: np.ndarray
    points: np.ndarray
    point_index: np.ndarray


class UnreachablePointError(ConfigError):
    """A point of a task's path is out of reach: its IK residual exceeds the tolerance."""


def _readonly(x: np.ndarray) -> np.ndarray:
    out = np.array(x, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class WorkspacePath:
    """Points of a frame's origin in the world frame, with their times.

    Attributes:
        frame: Name of the frame that follows the path (a URDF link or frame).
        times: Times of the points, strictly increasing (N,) [s].
        points: World positions of the frame's origin (N, 3) [m].
        tolerance: Largest IK residual accepted at a sample [m].
        sample_period: Period [s] at which the path is interpolated linearly between its points
            before the IK; None: the IK solves the points only.
        source: Where the path comes from, for messages (a file name).
    """

    frame: str
    times: np.ndarray
    points: np.ndarray
    tolerance: float
    sample_period: float | None = None
    source: str = "<task>"

    def __post_init__(self) -> None:
        """Check the shapes, the time order and the tolerances (ConfigError naming the entry)."""
        times = np.asarray(self.times, dtype=float)
        points = np.asarray(self.points, dtype=float)
        where = self.source
        if times.ndim != 1 or times.size < 1:
            raise ConfigError(f"{where}: times must be a list of at least one time [s]")
        if points.shape != (times.size, 3):
            raise ConfigError(f"{where}: points must be {times.size} rows of (x, y, z) [m], one "
                              f"per time; got shape {points.shape}")
        for name, values in (("time", times), ("point", points)):
            bad = np.flatnonzero(~np.isfinite(values).reshape(times.size, -1).all(axis=1))
            if bad.size:
                raise ConfigError(f"{where}: point {bad[0]}: {name} is not finite")
        step = np.flatnonzero(np.diff(times) <= 0.0)
        if step.size:
            k = step[0] + 1
            raise ConfigError(f"{where}: point {k} (t = {times[k]:g} s) is not after point "
                              f"{k - 1} (t = {times[k - 1]:g} s); times must increase strictly")
        if not self.tolerance > 0.0:
            raise ConfigError(f"{where}: tolerance = {self.tolerance!r} m; allowed > 0 m")
        if self.sample_period is not None and not self.sample_period > 0.0:
            raise ConfigError(f"{where}: sample_period = {self.sample_period!r} s; allowed > 0 s")
        object.__setattr__(self, "times", _readonly(times))
        object.__setattr__(self, "points", _readonly(points))

    def samples(self) -> PathSamples:
        """The samples the IK solves.

        Without a sample period, the points themselves; with one, every multiple of it within
        the path's span and every point's own time, the positions interpolated linearly
        between the points.
        """
        if self.sample_period is None or self.times.size == 1:
            return PathSamples(self.times, self.points, np.arange(self.times.size))
        start, end = self.times[0], self.times[-1]
        grid = start + self.sample_period * np.arange(int(np.floor((end - start)
                                                                   / self.sample_period)) + 1)
        nearest = np.abs(grid[:, None] - self.times[None, :]).min(axis=1)  # (N_grid,) [s]
        grid = grid[nearest > SAMPLE_MERGE * self.sample_period]  # a point's time is kept as is
        times = np.union1d(grid, self.times)  # (N_s,) [s]
        points = np.column_stack([np.interp(times, self.times, self.points[:, axis])
                                  for axis in range(3)])  # (N_s, 3) [m]
        index = np.searchsorted(self.times, times, side="right") - 1  # (N_s,)
        return PathSamples(times, points, index)


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Joint positions along a task's path, and the IK's residuals.

    Attributes:
        times: Sample times (N,) [s].
        q: Joint positions (N, n) [rad] (prismatic: [m]); continuous joints unwrapped.
        joint_names: Joint names, q's column order (n,).
        frame: The frame that follows the path.
        points: The points the IK solved (N, 3) [m].
        residual: Distance from the frame to its point at q (N,) [m].
        iterations: QP steps taken per sample (N,).
    """

    times: np.ndarray
    q: np.ndarray
    joint_names: tuple[str, ...]
    frame: str
    points: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray

    def table_text(self) -> str:
        """The CSV of a ``table`` reference: ``time,<joint>...`` with one row per sample."""
        rows = [",".join((TIME_COLUMN, *self.joint_names))]
        values = np.column_stack([self.times, self.q])  # (N, 1 + n)
        rows += [",".join(f"{x:.{TABLE_DIGITS}g}" for x in row) for row in values]
        return "\n".join(rows) + "\n"

    def speeds(self) -> np.ndarray:
        """Joint speeds between consecutive samples (N - 1, n) [rad/s] (prismatic: [m/s])."""
        return np.diff(self.q, axis=0) / np.diff(self.times)[:, None]


def default_start(robot: Robot) -> np.ndarray:
    """The IK's default start pose (n,): each joint's mid-range, 0 on a continuous one [rad]."""
    return 0.5 * (robot.range_min + robot.range_max)


def solve_task(robot: Robot, path: WorkspacePath, start: np.ndarray | None = None,
               settings: IkSettings | None = None) -> JointTrajectory:
    """The joint trajectory that brings `path.frame` along `path`, by differential IK.

    Args:
        robot: The robot.
        path: The frame's path.
        start: Joint positions (n,) [rad] the first sample's IK starts from and the posture
            task pulls towards; default `default_start`.
        settings: The IK's `hydftc.scenario.ik.IkSettings` (default: its defaults).

    Returns:
        The trajectory at every sample of `path.samples()`, with its residuals.

    Raises:
        UnreachablePointError: If a sample's residual exceeds `path.tolerance`.
        ModelError: If the frame does not exist.
    """
    from hydftc.scenario.ik import solve_positions  # lazy: pink and its QP solver

    times, points, index = path.samples()
    first = default_start(robot) if start is None else np.asarray(start, dtype=float)
    solution = solve_positions(robot, path.frame, points, first, settings)
    trajectory = JointTrajectory(_readonly(times), _readonly(solution.q), robot.joint_names,
                                 path.frame, _readonly(points), _readonly(solution.residual),
                                 solution.iterations)
    check_reach(trajectory, path, index)
    return trajectory


def check_reach(trajectory: JointTrajectory, path: WorkspacePath, index: np.ndarray) -> None:
    """Every sample's residual within the path's tolerance, else one line naming the first one.

    Args:
        trajectory: The solved trajectory.
        path: Its path (source and tolerance).
        index: Per sample, the path point at or before it (N,).

    Raises:
        UnreachablePointError: Naming the file, the point (and the sample between two points
            when the path is sampled), its time, the residual and the tolerance.
    """
    far = np.flatnonzero(trajectory.residual > path.tolerance)
    if not far.size:
        return
    k = far[0]
    t = trajectory.times[k]
    i = int(index[k])
    if t == path.times[i]:
        entry = f"point {i} (t = {t:g} s)"
    else:
        entry = f"the sample at t = {t:g} s between points {i} and {i + 1}"
    x, y, z = trajectory.points[k]
    raise UnreachablePointError(
        f"{path.source}: {entry} at ({x:g}, {y:g}, {z:g}) m is out of reach of frame "
        f"'{path.frame}': IK residual {trajectory.residual[k]:.3g} m > tolerance "
        f"{path.tolerance:g} m ({far.size} of {trajectory.times.size} samples out of reach)"
    )
