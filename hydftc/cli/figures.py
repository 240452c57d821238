"""The ``hydftc figures`` command: the controllers run and Figures 6-14 drawn.

``hydftc figures CONFIG --out DIR [--controllers A,B] [--formats png] [--jobs N] [--set K=V ...]``
(``hydftc figures configs/paper_fig.toml --out docs/figures`` regenerates docs/figures/).
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.cli.args import (
    JOBS_HELP,
    PLOT_FORMATS,
    add_backend,
    add_quiet,
    add_set,
    check_outputs,
    parse_controllers,
    parse_formats,
    parse_overrides,
    positive_int,
    progress_shown,
)
from hydftc.cli.exits import EXIT_OK
from hydftc.controllers.names import PAPER_CONTROLLERS as CONTROLLERS
from hydftc.simulation.config import load_config
from hydftc.studies import comparison


def _cmd_figures(args: argparse.Namespace) -> int:
    config = load_config(args.config, parse_overrides(args.set))
    explicit = args.controllers is not None
    controllers = parse_controllers(args.controllers or ",".join(CONTROLLERS))
    formats = parse_formats(args.formats)
    check_outputs([args.out])
    written = comparison.run_and_plot(config, controllers, args.out, formats=formats,
                                      shown=controllers if explicit else None, jobs=args.jobs,
                                      backend=args.backend, progress=progress_shown(args))
    print(f"wrote {len(written)} files to {args.out}")
    return EXIT_OK


def add_figures_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``figures CONFIG --out DIR [--controllers A,B] [--formats F,...]`` and the rest.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``figures`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("figures", help="run the controllers and draw Figures 6-14",
                                   description="Run the controllers on CONFIG (records in a "
                                   "temporary directory) and draw Figures 6-14, e.g. "
                                   "hydftc figures configs/paper_fig.toml --out docs/figures")
    parser.add_argument("config", metavar="CONFIG", help="scenario TOML file")
    parser.add_argument("--out", required=True, metavar="DIR", help="directory for the figures")
    parser.add_argument("--controllers", metavar="A,B,...",
                        help=f"controllers to run and show in every figure (default: "
                        f"{','.join(CONTROLLERS)}, the proposed one alone in Figures 8-13)")
    parser.add_argument("--formats", default="png", metavar="F,...",
                        help=f"comma-separated, of {','.join(PLOT_FORMATS)} (default: png)")
    parser.add_argument("--jobs", type=positive_int, metavar="N", help=JOBS_HELP)
    add_backend(parser)
    add_set(parser)
    add_quiet(parser)
    parser.set_defaults(handler=_cmd_figures)
    return parser
