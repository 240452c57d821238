"""The ``hydftc reproduce`` command: the paper's comparison and the reproduction document.

``hydftc reproduce CONFIG [--out docs/reproduction.md] [--json PATH] [--jobs N]
[--sensitivity FILE] [--set K=V ...]`` (`hydftc.studies.comparison.reproduce`).
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.analysis.beyond import load_beyond
from hydftc.cli.args import (
    JOBS_HELP,
    add_scenario_arguments,
    check_outputs,
    parse_overrides,
    positive_int,
    progress_shown,
)
from hydftc.cli.exits import EXIT_OK
from hydftc.studies import comparison


def _cmd_reproduce(args: argparse.Namespace) -> int:
    extra = comparison.load_experiments(args.sensitivity) if args.sensitivity else None
    check_outputs(files=[args.out, args.json])
    comparison.reproduce(args.config, args.out, extra, overrides=parse_overrides(args.set),
                         json_path=args.json, jobs=args.jobs, backend=args.backend,
                         command=args.command_line, progress=progress_shown(args),
                         beyond=load_beyond(args.sensitivity) if args.sensitivity else ())
    print(f"wrote {args.out}" + (f" and {args.json}" if args.json else ""))
    return EXIT_OK


def add_reproduce_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``reproduce CONFIG [--out PATH] [--jobs N] [--sensitivity FILE]`` and the rest.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``reproduce`` sub-parser (its handler is in ``handler``).
    """
    default = comparison.DEFAULT_OUT
    parser = subparsers.add_parser("reproduce", help="write docs/reproduction.md",
                                   description="Run the paper's comparison and write the "
                                   "generated reproduction document.")
    add_scenario_arguments(parser, "also write all metrics as JSON")
    parser.add_argument("--out", default=default, metavar="PATH",
                        help=f"Markdown file to write (default: {default})")
    parser.add_argument("--jobs", type=positive_int, metavar="N", help=JOBS_HELP)
    parser.add_argument("--sensitivity", metavar="FILE",
                        help="TOML file of [[experiment]] title/set entries run as variants")
    parser.set_defaults(handler=_cmd_reproduce)
    return parser
