"""The ``hydftc task`` command: a task file's path -> a joint trajectory table by IK.

``hydftc task FILE [-o OUT.csv]`` solves the task (`hydftc.simulation.task_file`), prints the IK
residuals (largest, mean, per path point) and the joint ranges and speeds, and writes the table
a ``table`` reference reads (``time,<joint>...``) to OUT.csv.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from hydftc.cli.args import check_outputs
from hydftc.cli.exits import EXIT_OK


def summary_lines(solution: Any) -> list[str]:
    """What ``hydftc task`` prints of a `TaskSolution`: residuals, joint ranges and speeds."""
    trajectory, robot, path = solution.trajectory, solution.robot, solution.task.path
    residual = trajectory.residual
    lines = [f"task {solution.task.source} ({robot.name}, frame '{trajectory.frame}'): "
             f"{residual.size} samples over {trajectory.times[0]:g}-{trajectory.times[-1]:g} s",
             f"IK residual [m]: max {residual.max():.3g}, mean {residual.mean():.3g} "
             f"(tolerance {path.tolerance:g})"]
    at_points = np.isin(trajectory.times, path.times)
    lines += [f"  point {k:3d}  t = {t:8.3f} s  residual {r:.3g} m"
              for k, (t, r) in enumerate(zip(trajectory.times[at_points], residual[at_points],
                                             strict=True))]
    speeds = np.abs(trajectory.speeds()).max(axis=0) if residual.size > 1 else 0 * robot.q_min
    lines.append("joint      min        max        limits                 max speed (URDF limit)")
    for i, name in enumerate(trajectory.joint_names):
        q = trajectory.q[:, i]
        lines.append(f"  {name:8s} {q.min():+9.4f}  {q.max():+9.4f}  "
                     f"[{robot.q_min[i]:+.4f}, {robot.q_max[i]:+.4f}]  {speeds[i]:.3g} "
                     f"({robot.model.velocityLimit[i]:g})")
    return lines


def _cmd_task(args: argparse.Namespace) -> int:
    from hydftc.core.atomic import write_atomic
    from hydftc.simulation.task_file import solve_task_file  # lazy: pink and its QP solver

    check_outputs(files=[args.out])
    solution = solve_task_file(args.file)
    print("\n".join(summary_lines(solution)))
    if args.out:
        write_atomic(args.out, solution.trajectory.table_text())
        print(f"wrote {args.out}")
    return EXIT_OK


def add_task_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``task FILE [-o OUT.csv]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``task`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser(
        "task", help="turn a frame's path into a joint trajectory by inverse kinematics",
        description="Solve a task file (a frame's path in the world frame with its times, "
                    "docs/guide/tasks.md) by differential inverse kinematics with pink, print "
                    "the IK residual of every point and the joints' ranges and speeds, and write "
                    "the joint trajectory as a table (time,<joint>...). A point whose residual "
                    "exceeds the tolerance stops the command, naming it.")
    parser.add_argument("file", help="task file (TOML)")
    parser.add_argument("-o", "--out", metavar="OUT.csv",
                        help="write the joint trajectory here (CSV: time [s], one column per "
                             "joint by name [rad or m])")
    parser.set_defaults(handler=_cmd_task)
    return parser
