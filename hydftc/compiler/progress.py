"""Progress a person can trust: bars for batches of runs, a notice while kernels compile.

Why tqdm (not rich): it is one small pure-Python package with no dependency of its own, it
writes to stderr and leaves stdout to the results (so ``hydftc compare ... > out.txt`` and
``| head`` stay clean), and ``tqdm.auto`` draws a notebook widget in Jupyter and a text bar in
a terminal from the same call. rich would bring pygments and markdown-it for a progress bar.

Everything here is quiet when its stream is not a terminal (a pipe, a file, CI) unless asked
otherwise, and always with ``enabled=False`` (``--quiet``).
"""

from __future__ import annotations

import contextlib
import html
import sys
import threading
import time
from collections.abc import Iterator
from typing import IO, Any

from hydftc.compiler.parallel import worker_count

#: Measured first-run compile time of the closed loop and one robot's kernels on the
#: project's 2-core VM, rounded up: in one process 45-50 s, shared with a compile worker
#: (docs/assumptions.md A98) 28-41 s (README, "Speed") [s].
FIRST_COMPILE_SECONDS = {"one process": 50, "several": 40}
#: A warm-up that loads cached machine code takes about 1 s; one still running after this
#: long is compiling, and the notice is printed [s].
COMPILE_NOTICE_DELAY = 2.0


def interactive(stream: IO[str] | None = None) -> bool:
    """Whether `stream` (default stderr) is a terminal a person is watching."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def resolve(enabled: bool | None, stream: IO[str] | None = None) -> bool:
    """`enabled`, or (None) whether `stream` is a terminal."""
    return interactive(stream) if enabled is None else bool(enabled)


def bar(total: int | float, description: str, enabled: bool | None = None,
        unit: str = "run", notebook: bool = False) -> Any:
    """A tqdm bar on stderr (a widget in Jupyter with `notebook`), disabled when not shown.

    Args:
        total: Number of steps.
        description: Text before the bar.
        enabled: Show it; None: only on a terminal (or in a notebook with `notebook`).
        unit: Name of one step.
        notebook: Use ``tqdm.auto`` (a Jupyter widget when running in a notebook). The widget
            shows `description` as HTML, so it is escaped there (names come from configs); the
            text bar it falls back to outside Jupyter shows it as given.
    """
    if notebook:
        from tqdm.auto import tqdm
        show = True if enabled is None else bool(enabled)
        if any(base.__module__ == "tqdm.notebook" for base in tqdm.__mro__):  # the widget
            description = html.escape(description)
    else:
        from tqdm import tqdm
        show = resolve(enabled)
    return tqdm(total=total, desc=description, unit=unit, disable=not show, file=sys.stderr,
                dynamic_ncols=True, leave=True)


def say(message: str, enabled: bool | None = None) -> None:
    """Print one ``hydftc: ...`` line on stderr when progress is shown."""
    if resolve(enabled):
        print(f"hydftc: {message}", file=sys.stderr, flush=True)


def first_compile_seconds() -> int:
    """About how long a first run compiles here [s]: shorter with compile workers (A98)."""
    several = worker_count() > 1
    return FIRST_COMPILE_SECONDS["several" if several else "one process"]


@contextlib.contextmanager
def compile_notice(robot: str, enabled: bool | None = None,
                   delay: float = COMPILE_NOTICE_DELAY) -> Iterator[None]:
    """Around a warm-up: say that kernels are compiling if it is still running after `delay`.

    Prints ``compiling kernels for <robot> (first run on this machine, about N s)`` only when
    the warm-up really takes that long (loading cached code takes about a second), and the
    time it took once done.
    """
    show = resolve(enabled)
    start = time.perf_counter()
    shown = threading.Event()
    expected = first_compile_seconds()  # here: a bad HYDFTC_COMPILE_WORKERS raises in this thread

    def notice() -> None:
        shown.set()
        say(f"compiling kernels for {robot} (first run on this machine, about {expected} s; "
            "cached afterwards)", show)

    timer = threading.Timer(delay, notice)
    timer.daemon = True
    if show:
        timer.start()
    try:
        yield
    finally:
        timer.cancel()
        if shown.is_set():
            say(f"compiled in {time.perf_counter() - start:.0f} s", show)
