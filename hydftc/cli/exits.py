"""Exit codes of the ``hydftc`` command and its one-line error message."""

from __future__ import annotations

import sys

EXIT_OK = 0
#: A simulation failure (`SimulationError`) or an I/O error.
EXIT_FAILURE = 1
#: Bad input: a missing file, an invalid config or ``--set``, an unknown controller.
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
#: Exit code of a command whose output pipe was closed by its reader (128 + SIGPIPE, as a
#: shell reports a process killed by SIGPIPE).
EXIT_BROKEN_PIPE = 141


def fail(message: str, code: int) -> int:
    """Print ``hydftc: error: <message>`` on stderr and return the exit code `code`."""
    print(f"hydftc: error: {message}", file=sys.stderr)
    return code
