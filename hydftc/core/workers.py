"""Local worker processes that end when the process that started them dies, even by kill -9.

`compare` and `sweep` run simulations in a `ProcessPoolExecutor`. If their process is killed
(kill -9, the OOM killer), nothing tells the workers: they finish their run and then wait on
the pool's queue forever. `worker_pool` starts every worker with two guards:

- Linux's parent-death signal set to SIGKILL (prctl PR_SET_PDEATHSIG), which the kernel sends
  the moment the parent exits, whatever the worker is doing (in compiled code included). It
  must be SIGKILL: a worker forked by `sweep` inherits its SIGTERM handler, which turns SIGTERM
  into a KeyboardInterrupt that the pool's worker loop catches and survives (why the SIGTERM
  this replaces was not effective). The kernel ties the signal to the parent's thread that
  forked the worker, and it applies only when that parent is the starting process;
- a watcher thread that waits for the starting process's exit (a pidfd, or polling where there
  is none) and ends the worker with `os._exit`. It covers the other cases (start methods whose
  workers are children of a server process, other platforms) as soon as the worker returns to
  Python: compiled code holds the interpreter lock, so at the end of the run in progress.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

EXIT_PARENT_DIED = 70  # exit status of a worker whose parent died (EX_SOFTWARE)
POLL_INTERVAL = 0.5  # [s] how often the watcher checks without a pidfd
_PR_SET_PDEATHSIG = 1  # Linux prctl option: a signal for this process when its parent dies


def worker_pool(jobs: int, ignore_interrupt: bool = False) -> ProcessPoolExecutor:
    """A process pool of `jobs` workers that end when this process dies.

    Args:
        jobs: Number of worker processes.
        ignore_interrupt: Whether workers ignore SIGINT (Ctrl-C reaches the whole process
            group; a parent that stops its workers itself sets this).
    """
    return ProcessPoolExecutor(max_workers=jobs, initializer=_init_worker,
                               initargs=(os.getpid(), ignore_interrupt))


def _init_worker(parent: int, ignore_interrupt: bool) -> None:
    if ignore_interrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)


def die_with_parent(parent: int) -> None:
    """End this process (status EXIT_PARENT_DIED) when process `parent` ends (module docstring).

    Args:
        parent: Process id of the process whose death ends this one.
    """
    if sys.platform.startswith("linux") and os.getppid() == parent:
        with contextlib.suppress(Exception):
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent and not process_alive(parent):  # it died before we got here
        os._exit(EXIT_PARENT_DIED)
    threading.Thread(target=_watch, args=(parent,), daemon=True,
                     name="hydftc-parent-watch").start()


def _watch(parent: int) -> None:
    """Block until process `parent` ends, then end this process."""
    pidfd = None
    with contextlib.suppress(AttributeError, OSError):  # no pidfd_open: poll
        pidfd = os.pidfd_open(parent)
    if pidfd is not None:
        select.select([pidfd], [], [])  # readable once the process has ended
    else:
        while process_alive(parent):
            time.sleep(POLL_INTERVAL)
    os._exit(EXIT_PARENT_DIED)


def process_alive(pid: int) -> bool:
    """Whether process `pid` exists (and is not a zombie awaiting its parent)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    with contextlib.suppress(OSError), open(f"/proc/{pid}/stat") as stat:
        return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    return True
