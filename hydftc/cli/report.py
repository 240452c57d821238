"""The ``hydftc report`` command: the summary figures and README of a sweep directory.

``hydftc report DIR [--out DIR/report] [--rmse-limit DEG]`` (`hydftc.studies.sweep.report`).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from hydftc.cli.args import positive_float
from hydftc.cli.exits import EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from hydftc.studies.sweep.report import RMSE_LIMIT, read_study, write_report  # lazy: matplotlib

    command = args.command_line
    study = read_study(Path(args.dir))
    if study:
        source = Path(str(study.get("study_file", "")))
        with_cwd = source.relative_to(Path.cwd()) if source.is_relative_to(Path.cwd()) else source
        command = f"hydftc sweep {with_cwd} --out {args.dir} && {command}"
    limit = RMSE_LIMIT if args.rmse_limit is None else args.rmse_limit
    written = write_report(args.dir, args.out, limit, command=command)
    print(f"wrote {len(written)} files to {written[-1].parent}")
    return EXIT_OK


def add_report_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``report DIR [--out DIR] [--rmse-limit DEG]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``report`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("report", help="summary figures and README of a sweep",
                                   description="Draw the summary figures of a sweep directory "
                                   "and write them with a Markdown summary (README.md).")
    parser.add_argument("dir", metavar="DIR", help="sweep directory (hydftc sweep --out DIR)")
    parser.add_argument("--out", metavar="DIR", help="report directory (default: DIR/report)")
    parser.add_argument("--rmse-limit", type=positive_float, default=None, metavar="DEG",
                        help="faulty-window RMSE above which a run counts as failed "
                        "(default: 0.5 deg)")
    parser.set_defaults(handler=_cmd_report)
    return parser
