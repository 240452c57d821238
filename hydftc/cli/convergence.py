"""The ``hydftc convergence`` command: the convergence study of the plant integration.

``hydftc convergence CONFIG [--out MD] [--json FILE] [--jobs N] [--quiet]``
(`hydftc.studies.convergence`).
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

from hydftc.core.atomic import check_writable, write_atomic
from hydftc.studies.convergence import analyse, convergence_markdown, run_study


def _cmd_convergence(args: argparse.Namespace) -> int:
    for target in (args.out, args.json):
        if target:
            check_writable(target)
    start = time.perf_counter()
    runs = run_study(args.config, args.jobs, None if not args.quiet else False)
    doc = analyse(args.config, runs)
    doc["study_wall_time"] = time.perf_counter() - start
    write_atomic(args.json, json.dumps(doc, indent=2, default=_json_default) + "\n")
    write_atomic(args.out, convergence_markdown(doc, args.command_line))
    print(f"chosen: {doc['chosen']}; wrote {args.out} and {args.json} in "
          f"{doc['study_wall_time']:.0f} s")
    return 0


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def add_convergence_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``convergence CONFIG [--out MD] [--json FILE] [--jobs N] [--quiet]``."""
    parser = subparsers.add_parser(
        "convergence", help="convergence study of the plant integration",
        description="Run CONFIG's paper controllers with a converged solution (RK4 at 10 us), "
        "a round-off ensemble around it, RK4 at every step from 25 us to the controller period "
        "and BS3 at several tolerances; compare Tables 3-6, detection times and trajectories; "
        "estimate and measure the stiffest mode; write Markdown and JSON.")
    parser.add_argument("config", metavar="CONFIG", help="scenario TOML file")
    parser.add_argument("--out", default="docs/convergence.md", metavar="MD",
                        help="Markdown report (default: docs/convergence.md)")
    parser.add_argument("--json", default="docs/convergence.json", metavar="FILE",
                        help="JSON numbers (default: docs/convergence.json)")
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="worker processes (default: the cores)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=_cmd_convergence)
    return parser


