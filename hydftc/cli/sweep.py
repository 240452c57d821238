"""The ``hydftc sweep`` command: a study of many scenarios, resumable.

``hydftc sweep STUDY --out DIR [--scheduler ADDRESS] [--jobs N] [--backend B] [--dry-run]``
expands a study file (format in `hydftc.studies.sweep.study`) into runs, prints their number,
and runs those without a result file ``DIR/runs/<id>.json`` on local processes, or on the Dask
cluster at ``--scheduler``; it then rebuilds ``DIR/results.parquet`` / ``.csv``. A failed run is
recorded, not fatal (exit 0); Ctrl-C keeps what finished (exit 130) and the same command
resumes. ``--dry-run`` lists the runs (id and swept values) and runs nothing.
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.cli.args import (
    UsageError,
    add_backend,
    add_quiet,
    check_outputs,
    positive_int,
    progress_shown,
)
from hydftc.cli.exits import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK, fail


def _cmd_sweep(args: argparse.Namespace) -> int:
    from hydftc.studies.sweep.execute import WorkerError, run_sweep  # lazy: the sweep machinery
    from hydftc.studies.sweep.study import load_study

    study = load_study(args.config)
    runs = study.expand()
    invalid = sum(r.error is not None for r in runs)
    print(f"{study.name}: {len(runs)} runs" + (f" ({invalid} invalid)" if invalid else ""),
          flush=True)
    if args.dry_run:
        for run in runs:
            note = f"  INVALID: {run.error}" if run.error else ""
            print(f"{run.id}  {run.label()}{note}")
        return EXIT_OK
    if not args.out:
        raise UsageError("sweep: --out DIR is required (or use --dry-run)")
    check_outputs([args.out])
    try:
        summary = run_sweep(study, args.out, runs=runs, scheduler=args.scheduler,
                            jobs=args.jobs, backend=args.backend, progress=progress_shown(args))
    except WorkerError as err:
        return fail(str(err), EXIT_FAILURE)
    except KeyboardInterrupt:
        return fail(f"interrupted; finished runs are saved in {args.out}/runs, rerun the same "
                    "command to resume", EXIT_INTERRUPTED)
    print(f"ran {len(summary.executed)} runs ({summary.failed} failed), skipped "
          f"{summary.skipped} already done, in {summary.wall_time:.1f} s; wrote "
          + ", ".join(str(p) for p in summary.tables))
    return EXIT_OK


def add_sweep_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``sweep STUDY [--out DIR] [--scheduler ADDRESS] [--jobs N] [--dry-run]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``sweep`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("sweep", help="run a study of many scenarios, resumable",
                                   description="Expand a study file into runs and run those "
                                   "without a result in DIR/runs/, in parallel on local "
                                   "processes or on a Dask cluster; rebuild DIR/results.parquet "
                                   "and DIR/results.csv.")
    parser.add_argument("config", metavar="STUDY", help="study TOML file (configs/sweep_*.toml)")
    parser.add_argument("--out", metavar="DIR",
                        help="sweep directory (required unless --dry-run)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="address of a running Dask scheduler, e.g. tcp://host:8786 "
                        "(default: local processes)")
    parser.add_argument("--jobs", type=positive_int, metavar="N",
                        help="local worker processes (default: the CPU count); with --scheduler "
                        "the most runs in flight (default: twice the cluster's threads)")
    add_backend(parser)
    add_quiet(parser)
    parser.add_argument("--dry-run", action="store_true",
                        help="list the runs (id and swept values) and run nothing")
    parser.set_defaults(handler=_cmd_sweep)
    return parser
