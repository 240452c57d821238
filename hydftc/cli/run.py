"""The ``hydftc run`` command: one controller on one scenario, its metrics printed.

``hydftc run CONFIG --controller NAME [--backend compiled|python] [--json PATH] [--out DIR]
[--set K=V ...]``; ``--out DIR`` also saves the run as the HDF5 record ``DIR/<controller>.h5``.
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.analysis.paper import is_paper_scenario
from hydftc.analysis.report import faults_text, tables_text
from hydftc.cli.args import add_scenario_arguments, check_outputs, parse_overrides, progress_shown
from hydftc.cli.exits import EXIT_OK
from hydftc.controllers.registry import registry
from hydftc.model import load_robot
from hydftc.simulation.config import load_config
from hydftc.studies import comparison


def valve_groups_text(config: dict) -> str:
    """A line naming the robot's valve groups and their cylinders, or "" if it has none.

    The tables name a group by its valve: its cylinders share one pressure pair, so a fault of
    either is detected and identified on the group (docs/assumptions.md A102).
    """
    robot = load_robot(config["robot"]["urdf"])
    groups = robot.valve_groups
    labels = [label for label, group in zip(groups.labels(robot.all_actuators), groups.members,
                                            strict=True) if len(group) > 1]
    if not labels:
        return ""
    return ("\nvalve groups (one pressure pair each: a fault of one of its cylinders is detected "
            "and identified on the group, docs/assumptions.md A102): " + "; ".join(labels))


def _cmd_run(args: argparse.Namespace) -> int:
    config = load_config(args.config, parse_overrides(args.set))
    registry.factory(args.controller)
    check_outputs([args.out], [args.json])
    metrics = comparison.run_controller(config, args.controller, args.backend, out=args.out,
                                        progress=progress_shown(args))
    results = {args.controller: metrics}
    print(tables_text(results, with_paper=is_paper_scenario(config)))
    print()
    print(faults_text(results))
    if groups := valve_groups_text(config):
        print(groups)
    print(f"\nreal-time factor: {metrics.real_time_factor:.3g} "
          f"(wall time {metrics.wall_time:.2f} s)")
    if args.json:
        comparison.write_json(args.json, comparison.comparison_json(config, results))
    if args.out:
        print(f"wrote {comparison.record_path(args.out, args.controller)}")
    return EXIT_OK


def add_run_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``run CONFIG --controller NAME [--out DIR]`` and the scenario options.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``run`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("run", help="run one controller", description="Run one "
                                   "controller and print its metrics (against the paper on the "
                                   "paper's scenario).")
    add_scenario_arguments(parser, "write the metrics as JSON")
    parser.add_argument("--controller", required=True, metavar="NAME",
                        help="registered controller")
    parser.add_argument("--out", metavar="DIR", help="also save the run as DIR/<controller>.h5")
    parser.set_defaults(handler=_cmd_run)
    return parser
