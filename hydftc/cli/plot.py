"""The ``hydftc plot`` command: Figures 6-14 drawn from run records.

``hydftc plot RECORD... --out DIR [--formats png,pdf] [--controllers A,B]``
(`hydftc.visualisation.plots`).
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.cli.args import PLOT_FORMATS, check_outputs, parse_formats, parse_names
from hydftc.cli.exits import EXIT_OK
from hydftc.results.run_result import load_run


def _cmd_plot(args: argparse.Namespace) -> int:
    from hydftc.visualisation.plots import (
        plot_records,  # lazy: matplotlib only for plotting commands
    )

    formats = parse_formats(args.formats)
    check_outputs([args.out])
    chosen = parse_names(args.controllers) if args.controllers else None
    records = [load_run(path) for path in args.records]
    written = plot_records(records, args.out, formats=formats, controllers=chosen)
    print(f"wrote {len(written)} files to {args.out}")
    return EXIT_OK


def add_plot_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``plot RECORD... --out DIR [--formats F,...] [--controllers A,B]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``plot`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("plot", help="draw Figures 6-14 from run records",
                                   description="Draw the equivalents of the paper's Figures "
                                   "6-14 from one or more run records (controllers overlaid).")
    parser.add_argument("records", nargs="+", metavar="RECORD", help="run record (.h5)")
    parser.add_argument("--out", required=True, metavar="DIR", help="directory for the figures")
    parser.add_argument("--formats", default="png,pdf", metavar="F,...",
                        help=f"comma-separated, of {','.join(PLOT_FORMATS)} (default: png,pdf)")
    parser.add_argument("--controllers", metavar="A,B,...",
                        help="show only these controllers' runs, in every figure (default: all "
                        "runs in Figures 6, 7 and 14, the proposed controller's in Figures "
                        "8-13)")
    parser.set_defaults(handler=_cmd_plot)
    return parser
