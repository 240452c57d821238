"""The ``hydftc replay`` command: records animated in meshcat, live or as standalone HTML."""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from pathlib import Path
from typing import Any

from hydftc.cli.args import bounded
from hydftc.results.run_result import load_run
from hydftc.visualisation.replay import (
    COLOR_MODES,
    DEFAULT_FPS,
    DEFAULT_SPEED,
    HOST_ENV_WARNING,
    LAYOUTS,
    LOOPBACK,
    MAX_FPS,
    close,
    replay,
)

_fps = bounded(int, lambda value: 1 <= value <= MAX_FPS, f"an integer in [1, {MAX_FPS}]")
_speed = bounded(float, lambda value: math.isfinite(value) and value > 0, "a number > 0")


def _stop(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def _cmd_replay(args: argparse.Namespace) -> int:
    options = {"fps": args.fps, "speed": args.speed, "color_by": args.color_by,
               "layout": args.layout}
    if args.html:
        start = time.perf_counter()
        path = replay([load_run(r) for r in args.records], html=args.html, **options)
        size = Path(path).stat().st_size / 1e6
        print(f"wrote {path} ({size:.1f} MB, {time.perf_counter() - start:.1f} s)")
        return 0
    if args.host != LOOPBACK:
        print(f"hydftc: warning: {HOST_ENV_WARNING.format(host=args.host)}", file=sys.stderr)
    # SIGTERM (kill, a service manager) stops the server child as Ctrl-C does.
    previous = signal.signal(signal.SIGTERM, _stop)
    vis = None
    try:
        vis = replay([load_run(r) for r in args.records], open_browser=args.open,
                     host=args.host, **options)
        print("serving the replay; press Ctrl+C to stop", file=sys.stderr, flush=True)
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        return 0
    finally:
        if vis is not None:
            close(vis)
        signal.signal(signal.SIGTERM, previous)


def add_replay_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``replay RECORD [--html OUT.html] [--speed X] [--fps N] [--color-by M]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``replay`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser(
        "replay", help="replay a run record in meshcat",
        description="Animate a run record in meshcat: live in the browser (a local server), "
        "or as one standalone HTML file with --html.")
    parser.add_argument("records", nargs="+", metavar="RECORD",
                        help="run record file (HDF5); several are shown together")
    parser.add_argument("--layout", choices=LAYOUTS, default="side",
                        help="several records side by side or overlaid (default: side)")
    parser.add_argument("--host", default=LOOPBACK, metavar="ADDRESS",
                        help=f"address the live server listens on (default: {LOOPBACK}, this "
                        "machine only; anything else is reachable from the network)")
    parser.add_argument("--html", metavar="OUT.html",
                        help="write a standalone HTML file instead of serving")
    parser.add_argument("--speed", type=_speed, default=DEFAULT_SPEED, metavar="X",
                        help=f"playback speed, simulated s per real s (default: {DEFAULT_SPEED})")
    parser.add_argument("--fps", type=_fps, default=DEFAULT_FPS, metavar="N",
                        help=f"frames per simulated second (default: {DEFAULT_FPS})")
    parser.add_argument("--color-by", choices=COLOR_MODES, default="pressure",
                        help="barrel colour: chamber pressure difference or fault state "
                        "(default: pressure)")
    parser.add_argument("--open", action="store_true", help="open the live viewer in a browser")
    parser.set_defaults(handler=_cmd_replay)
    return parser
