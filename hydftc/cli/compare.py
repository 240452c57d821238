"""The ``hydftc compare`` command: controllers run in parallel, compared with the paper.

``hydftc compare CONFIG [--controllers proposed,bc2,bca] [--jobs N] [--backend B] [--json PATH]
[--out DIR] [--set K=V ...]``; prints Tables 3-6 with the paper's values, the fault figures and
the ordering checks. ``--out DIR`` also saves each run as ``DIR/<controller>.h5``; the
``--json`` layout is `hydftc.studies.comparison`'s.
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.analysis.report import scenario_comparison_text
from hydftc.cli.args import (
    JOBS_HELP,
    add_scenario_arguments,
    check_outputs,
    parse_controllers,
    parse_overrides,
    positive_int,
    progress_shown,
)
from hydftc.cli.exits import EXIT_OK
from hydftc.controllers.names import PAPER_CONTROLLERS as CONTROLLERS
from hydftc.simulation.config import load_config
from hydftc.studies import comparison


def _cmd_compare(args: argparse.Namespace) -> int:
    config = load_config(args.config, parse_overrides(args.set))
    controllers = parse_controllers(args.controllers)
    check_outputs([args.out], [args.json])
    results = comparison.run_all(config, controllers, args.backend, args.jobs,
                                 progress_shown(args), out=args.out)
    print(scenario_comparison_text(config, results))
    print("\nreal-time factor: " + ", ".join(
        f"{n} {m.real_time_factor:.3g}" for n, m in results.items()))
    if args.json:
        comparison.write_json(args.json, comparison.comparison_json(config, results))
    if args.out:
        print("wrote " + ", ".join(str(comparison.record_path(args.out, n)) for n in controllers))
    return EXIT_OK


def add_compare_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``compare CONFIG [--controllers A,B] [--jobs N] [--out DIR]`` and the rest.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``compare`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("compare", help="run several controllers, compare with the "
                                   "paper", description="Run controllers in parallel and print "
                                   "Tables 3-6 with the paper's values, fault figures and "
                                   "ordering checks.")
    add_scenario_arguments(parser, "write all metrics as JSON")
    parser.add_argument("--controllers", default=",".join(CONTROLLERS), metavar="A,B,...",
                        help=f"comma-separated names (default: {','.join(CONTROLLERS)})")
    parser.add_argument("--jobs", type=positive_int, metavar="N", help=JOBS_HELP)
    parser.add_argument("--out", metavar="DIR", help="also save each run as DIR/<controller>.h5")
    parser.set_defaults(handler=_cmd_compare)
    return parser
