"""The ``hydftc calibrate`` command: detection thresholds and identifier gains for a robot.

``hydftc calibrate CONFIG [--runs N] [--margin X] [--seed S] [--out FILE]``
(`hydftc.studies.calibration`).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from hydftc.cli.args import bounded
from hydftc.studies.calibration import (
    DEFAULT_MARGIN,
    DEFAULT_RUNS,
    calibrate,
    summary_lines,
    write_fragment,
)

_margin = bounded(float, lambda value: math.isfinite(value) and value > 1.0, "a number > 1")
_count = bounded(int, lambda value: value >= 1, "an integer >= 1")


def _cmd_calibrate(args: argparse.Namespace) -> int:
    cal = calibrate(args.config, args.runs, args.margin, args.seed)
    print("\n".join(summary_lines(cal)))
    out = args.out or str(Path(args.config).with_suffix("")) + "_calibration.toml"
    print(f"wrote {write_fragment(cal, out)}")
    return 0


def add_calibrate_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``calibrate CONFIG [--runs N] [--margin X] [--seed S] [--out FILE]``."""
    parser = subparsers.add_parser(
        "calibrate", help="calibrate detection thresholds and identifier gains",
        description="Run short healthy scenarios of CONFIG, set each actuator's detection "
        "threshold to MARGIN times its largest healthy residual and scale the identifier gain "
        "to the paper's identification rate; measure false alarms on fresh healthy runs and "
        "the detection delay of the config's faults; write a TOML fragment to include.")
    parser.add_argument("config", metavar="CONFIG", help="scenario TOML file")
    parser.add_argument("--runs", type=_count, default=DEFAULT_RUNS, metavar="N",
                        help=f"healthy calibration runs (default: {DEFAULT_RUNS})")
    parser.add_argument("--margin", type=_margin, default=DEFAULT_MARGIN, metavar="X",
                        help=f"threshold / largest healthy residual (default: {DEFAULT_MARGIN:g})")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="seed of the drawn references and noise (default: 0)")
    parser.add_argument("--out", metavar="FILE",
                        help="fragment to write (default: CONFIG's name + _calibration.toml)")
    parser.set_defaults(handler=_cmd_calibrate)
    return parser


