"""Task files: a TOML ``[task]`` section (and a CSV of the path) -> a joint trajectory table.

A task file names the robot and the frame, gives the frame's path in the world frame, either in
a CSV file (``path``: a header ``time,x,y,z`` in any order, one row per point, [s] and [m]) or
inline (``times`` and ``points``), and the tolerance on the IK residual [m]::

    [robot]
    urdf = "../robots/hyq_leg.urdf"

    [task]
    frame = "foot"
    path = "leg_swing_stance_path.csv"
    tolerance = 1e-6        # [m]
    sample_period = 0.01    # [s]; 0: the points only
    start = [-0.2, 1.4]     # [rad]; []: the middle of each joint's range

`solve_task_file` solves it (`hydftc.scenario.task.solve_task`); `JointTrajectory.table_text` is
the CSV a ``table`` reference reads (``hydftc task FILE -o OUT.csv``). Paths are relative to
the task file. The keys are listed in docs/guide/tasks.md.
"""

from __future__ import annotations

import csv
import difflib
import io
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.core.schema import Field, nonnegative, positive
from hydftc.model.robot import Robot, load_robot
from hydftc.scenario.task import JointTrajectory, WorkspacePath, solve_task
from hydftc.simulation.config import read_toml, resolve_table

if TYPE_CHECKING:
    from hydftc.scenario.ik import IkSettings

#: The columns of a path CSV: time [s] and the world position (x, y, z) [m].
PATH_COLUMNS = ("time", "x", "y", "z")

#: The schema of a task file (``points``, a list of (x, y, z), is checked by `_inline_points`).
TASK_SCHEMA: dict[str, Any] = {
    "robot": {"urdf": Field("path")},
    "task": {
        "frame": Field("str"),
        "path": Field("path", ""),
        "times": Field("floats", [], "s"),
        "tolerance": positive("m"),
        "sample_period": nonnegative("s", 0.0),
        "start": Field("floats", [], "rad"),
    },
}
#: Keys of ``[task]`` outside `TASK_SCHEMA` (their own checks).
POINTS_KEY = "points"


class TaskFile(NamedTuple):
    """A task file, read and checked (the robot is not loaded yet).

    Attributes:
        source: The task file.
        urdf: The robot's URDF file.
        path: The frame's path.
        start: The IK's start pose (n,) [rad], or None for the middle of the joint ranges.
    """

    source: Path
    urdf: Path
    path: WorkspacePath
    start: np.ndarray | None


class TaskSolution(NamedTuple):
    """A solved task file: its robot and the joint trajectory."""

    task: TaskFile
    robot: Robot
    trajectory: JointTrajectory


def load_task(file: str | Path) -> TaskFile:
    """Read and check a task file (TOML) and its path CSV.

    Raises:
        ConfigError: One line naming the file and the key, row or column at fault: an unknown
            or missing key, both or neither of ``path`` and ``points``, a CSV without one of
            the columns time, x, y, z, a value that is not a number, times out of order.
    """
    file = Path(file)
    data = read_toml(file, "task")
    task_data = data.get("task")
    points = task_data.pop(POINTS_KEY, None) if isinstance(task_data, dict) else None
    try:
        resolved = resolve_table("", TASK_SCHEMA, data, file.parent)
    except ConfigError as err:
        raise ConfigError(f"{file}: {err}") from None
    task = resolved["task"]
    if bool(task["path"]) == (points is not None):
        raise ConfigError(f"{file}: [task] needs either path (a CSV of time,x,y,z) or times and "
                          "points, not both and not neither")
    if task["path"]:
        times, xyz = read_path_csv(Path(task["path"]))
        source = task["path"]
    else:
        times, xyz = _inline_points(file, task["times"], points)
        source = f"{file}: task.points"
    period = task["sample_period"] or None
    path = WorkspacePath(task["frame"], times, xyz, task["tolerance"], period, source)
    start = np.asarray(task["start"], dtype=float) if task["start"] else None
    return TaskFile(file, Path(resolved["robot"]["urdf"]), path, start)


def _inline_points(file: Path, times: list[float], points: Any) -> tuple[np.ndarray, np.ndarray]:
    """``times`` and ``points`` of the task section as arrays (N,) [s] and (N, 3) [m]."""
    rows = points if isinstance(points, list) else [None]
    for k, row in enumerate(rows):
        if not (isinstance(row, list) and len(row) == 3
                and all(isinstance(x, int | float) and not isinstance(x, bool) for x in row)):
            raise ConfigError(f"{file}: task.points[{k}] = {row!r} must be [x, y, z] in m")
    if len(rows) != len(times):
        raise ConfigError(f"{file}: task.points has {len(rows)} points and task.times "
                          f"{len(times)} times; give one time per point")
    return np.asarray(times, dtype=float), np.asarray(rows, dtype=float)


def read_path_csv(file: Path) -> tuple[np.ndarray, np.ndarray]:
    """The times (N,) [s] and points (N, 3) [m] of a path CSV with columns time, x, y, z.

    Raises:
        ConfigError: Naming the file and the column or row at fault.
    """
    try:
        text = file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{file}: cannot read the path CSV ({err})") from None
    rows = [row for row in csv.reader(io.StringIO(text)) if row and not row[0].startswith("#")]
    if not rows:
        raise ConfigError(f"{file}: empty; a path CSV needs a header {','.join(PATH_COLUMNS)}")
    header = [name.strip() for name in rows[0]]
    missing = [name for name in PATH_COLUMNS if name not in header]
    extra = [name for name in header if name not in PATH_COLUMNS]
    if missing or extra or len(header) != len(PATH_COLUMNS):
        raise ConfigError(f"{file}: columns {','.join(header)}; a path CSV has exactly the "
                          f"columns {','.join(PATH_COLUMNS)} (in any order)")
    order = [header.index(name) for name in PATH_COLUMNS]
    values = np.empty((len(rows) - 1, len(PATH_COLUMNS)))  # (N, 4)
    for k, row in enumerate(rows[1:]):
        values[k] = _csv_row(file, k, row, order)
    if values.shape[0] == 0:
        raise ConfigError(f"{file}: no points below the header")
    return values[:, 0], values[:, 1:]


def _csv_row(file: Path, k: int, row: list[str], order: list[int]) -> np.ndarray:
    """Point k's (time, x, y, z) of a CSV row, in `PATH_COLUMNS` order (4,)."""
    if len(row) != len(order):
        raise ConfigError(f"{file}: point {k} has {len(row)} values; the header has "
                          f"{len(order)}")
    try:
        return np.array([float(row[i]) for i in order])
    except ValueError:
        raise ConfigError(f"{file}: point {k}: {','.join(row)} holds a value that is not a "
                          "number") from None


def solve_task_file(file: str | Path, settings: IkSettings | None = None) -> TaskSolution:
    """Load a task file and its robot, and solve the IK along its path.

    Raises:
        ConfigError: A bad task file, or a start pose of the wrong length.
        UnreachablePointError: A point out of reach (residual above the tolerance).
        ModelError: A bad robot file, or a frame it does not have.
    """
    task = load_task(file)
    robot = load_robot(task.urdf)
    _check_frame(task, robot)
    if task.start is not None and task.start.shape != (robot.n,):
        raise ConfigError(f"{task.source}: task.start has {task.start.size} values; robot "
                          f"'{robot.name}' has {robot.n} joints ({', '.join(robot.joint_names)})")
    return TaskSolution(task, robot, solve_task(robot, task.path, task.start, settings))


def _check_frame(task: TaskFile, robot: Robot) -> None:
    """The task's frame is one of the robot's (ConfigError naming the file and the closest)."""
    frame = task.path.frame
    if robot.model.existFrame(frame):
        return
    names = [f.name for f in robot.model.frames]
    close = difflib.get_close_matches(frame, names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ConfigError(f"{task.source}: task.frame = {frame!r} is not a frame of robot "
                      f"'{robot.name}' ({robot.path.name}){hint}")
