"""The ``hydftc`` parser, its commands and its error handling.

Every command lives in its own module of `hydftc.cli` with its ``add_<command>_command``;
`build_parser` registers them in the order ``hydftc --help`` lists them. ``replay`` imports
meshcat, so it is registered in full only when it is the command run (docs/assumptions.md A90).

Exit codes (`hydftc.cli.exits`): 0 success, 1 simulation failure (`SimulationError`) or an I/O
error, 2 bad input (missing file, invalid config or ``--set``, unknown controller), 130
interrupted, 141 stdout's reader gone. Errors print one line ``hydftc: error: <message>`` on
stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from hydftc import __version__
from hydftc.cli.cache import add_cache_command
from hydftc.cli.calibrate import add_calibrate_command
from hydftc.cli.compare import add_compare_command
from hydftc.cli.convergence import add_convergence_command
from hydftc.cli.exits import (
    EXIT_BROKEN_PIPE,
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_USAGE,
    fail,
)
from hydftc.cli.figures import add_figures_command
from hydftc.cli.isolability import add_isolability_command
from hydftc.cli.plot import add_plot_command
from hydftc.cli.report import add_report_command
from hydftc.cli.reproduce import add_reproduce_command
from hydftc.cli.run import add_run_command
from hydftc.cli.sweep import add_sweep_command
from hydftc.cli.task import add_task_command
from hydftc.core.errors import HydftcError, SimulationError
from hydftc.simulation.runner import DEPRECATED_BACKENDS

#: The command whose module imports meshcat, and its line in ``hydftc --help``.
REPLAY = "replay"
REPLAY_HELP = "replay a run record in meshcat"


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``hydftc: error: <message>``."""

    def error(self, message: str) -> NoReturn:  # noqa: D102 (argparse API)
        command = self.prog.removeprefix("hydftc").strip()
        where = f"{command}: " if command else ""
        self.exit(EXIT_USAGE, f"hydftc: error: {where}{message}\n")


def command_word(argv: Sequence[str] | None) -> str | None:
    """The command an argument list names: its first word that is not an option (or None)."""
    return next((word for word in argv or () if not word.startswith("-")), None)


def _add_replay(sub: Any, command: str | None) -> None:
    """The ``replay`` command, in full only when it is the one run.

    Importing meshcat takes over half a second; any other command needs only the name and the
    help line that ``hydftc --help`` lists.
    """
    if command == REPLAY:
        from hydftc.cli.replay import add_replay_command  # lazy: meshcat, for replay only

        add_replay_command(sub)
    else:
        sub.add_parser(REPLAY, help=REPLAY_HELP)


def build_parser(command: str | None = REPLAY) -> argparse.ArgumentParser:
    """The argument parser of the ``hydftc`` command.

    Args:
        command: The command that will be parsed (`command_word` of the arguments); a command
            with heavy imports (``replay``) is defined in full only when it is this one. The
            default defines every command in full.
    """
    parser = _Parser(prog="hydftc", description="Hydraulic manipulator FTC simulations.")
    parser.add_argument("--version", action="version", version=f"hydftc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_run_command(sub)
    add_compare_command(sub)
    add_plot_command(sub)
    add_figures_command(sub)
    add_reproduce_command(sub)
    add_sweep_command(sub)
    add_report_command(sub)
    add_cache_command(sub)
    _add_replay(sub, command)
    add_calibrate_command(sub)
    add_convergence_command(sub)
    add_isolability_command(sub)
    add_task_command(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hydftc`` console script; returns the exit code.

    Args:
        argv: The arguments after ``hydftc``; None: ``sys.argv[1:]``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser(command_word(argv)).parse_args(argv)
    except SystemExit as exit_:  # --help, --version, usage errors
        return exit_.code if isinstance(exit_.code, int) else EXIT_USAGE
    args.command_line = "hydftc " + shlex.join(argv)
    if getattr(args, "backend", None) in DEPRECATED_BACKENDS:  # one release: a notice, then on
        new = DEPRECATED_BACKENDS[args.backend]
        print(f"hydftc: warning: --backend {args.backend} is deprecated; use --backend {new}",
              file=sys.stderr)
        args.backend = new
    try:
        return args.handler(args)
    except SimulationError as err:
        return fail(str(err), EXIT_FAILURE)
    except HydftcError as err:
        return fail(str(err), EXIT_USAGE)
    except BrokenPipeError:
        return closed_pipe()
    except OSError as err:
        return fail(f"{err.filename or ''}: {err.strerror or err}", EXIT_FAILURE)
    except KeyboardInterrupt:
        return fail("interrupted", EXIT_INTERRUPTED)


def closed_pipe() -> int:
    """The reader of stdout went away (``hydftc ... | head``): end quietly.

    stdout is pointed at /dev/null so that the interpreter's final flush of what is still
    buffered does not fail again (Python's documented recipe for SIGPIPE).
    """
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return EXIT_BROKEN_PIPE


def entry_point() -> None:
    """The console script: `main`, and a quiet end if stdout's reader left meanwhile."""
    code = main()
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        code = closed_pipe()
    raise SystemExit(code)
