"""A loop's first compilation shared between processes: its parts side by side, on every core.

numba compiles in one thread: a cold start of the closed loop is one core's work for tens of
seconds, most of it in the loop's few large parts (the law, the plant's sample), which do not
depend on each other. `compile_side_by_side` compiles such parts at once, one job per process:
this process compiles the first job, worker processes (`python -m hydftc.compiler.parallel`, not
`multiprocessing`, which would re-import the user's main script) compile the others into
numba's disk cache, and the loop's own compilation afterwards loads them from there. Nothing
compiled differs: each part is compiled for the signature the loop calls it with, by the same
numba, into the same cache (docs/assumptions.md A98).

It does nothing when the loop is cached already, when JIT is disabled, when numba has no disk
cache for it, when fewer than two cores are available, or with ``HYDFTC_COMPILE_WORKERS=1``
(the number of processes, this one included; default: the cores this process may run on). A
worker that fails costs time, not correctness: this process then compiles that part itself, as
it always did, and warns.
"""

from __future__ import annotations

import importlib
import os
import pickle
import subprocess
import sys
import tempfile
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

from numba import config, typeof, types

from hydftc.compiler.handles import Handle, HandleType
from hydftc.core.errors import ConfigError

WORKERS_VARIABLE = "HYDFTC_COMPILE_WORKERS"
PACKAGE_ROOT = Path(__file__).resolve().parents[2]  # the directory holding hydftc/


class Call(NamedTuple):
    """One call a loop makes: a module-level numba function and arguments of the loop's types.

    Attributes:
        function: The numba dispatcher.
        arguments: Example arguments: values, `Handle`s, or NamedTuples, which compiled
            loops receive by handle (`hydftc.compiler.handles`).
    """

    function: Any
    arguments: tuple


def numba_type(value: Any) -> Any:
    """The numba type of a loop argument; a NamedTuple is typed as a handle to it."""
    if isinstance(value, Handle):
        return value.numba_type
    kind = typeof(value)
    return HandleType(kind) if isinstance(kind, types.BaseNamedTuple) else kind


def signature(call: Call) -> tuple:
    """The argument types `call.function` is compiled for."""
    return tuple(numba_type(a) for a in call.arguments)


def is_compiled(function: Any, arguments: tuple) -> bool:
    """Whether `function` has machine code for these arguments, in memory or in the disk cache."""
    kinds = signature(Call(function, arguments))
    if kinds in function.overloads:
        return True
    if not has_disk_cache(function):
        return False
    cache = function._cache
    key = cache._index_key(kinds, function.targetctx.codegen())
    return key in cache._cache_file._load_index()


def has_disk_cache(function: Any) -> bool:
    """Whether numba keeps `function`'s machine code on disk (`cache=True` and a writable place)."""
    return hasattr(function._cache, "_cache_file")  # a NullCache has none


def worker_count() -> int:
    """Processes a cold compilation may use, this one included (``HYDFTC_COMPILE_WORKERS``)."""
    text = os.environ.get(WORKERS_VARIABLE)
    if text is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
            os.cpu_count() or 1)
    if not text.strip().isdigit() or int(text) < 1:
        raise ConfigError(f"environment variable {WORKERS_VARIABLE} = {text!r} must be a "
                          "whole number >= 1 (1: compile in this process only)")
    return int(text)


def _job_payload(calls: Sequence[Call]) -> bytes:
    """A job as a worker reads it: (module, qualified name, signature) per call, pickled."""
    named = []
    for call in calls:
        py = call.function.py_func
        if "<locals>" in py.__qualname__:
            raise TypeError(f"{py.__qualname__} is not importable: only module-level functions "
                            "can be compiled in a worker")
        named.append((py.__module__, py.__qualname__, signature(call)))
    return pickle.dumps(named)


def _start_worker(calls: Sequence[Call], job: Path) -> subprocess.Popen:
    """A worker process compiling `calls` in order, reading the pickled job from `job`.

    Its messages go to `job` with the suffix ``.err``: a file, since a pipe left unread while
    this process compiles could fill and stall the worker.
    """
    job.write_bytes(_job_payload(calls))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(PACKAGE_ROOT), env.get("PYTHONPATH"))
                                        if p)
    with job.with_suffix(".err").open("wb") as err:
        return subprocess.Popen(
            [sys.executable, "-m", "hydftc.compiler.parallel", str(job)],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err, env=env,
        )


def _start_workers(shares: Sequence[Sequence[Call]],
                   scratch: Path) -> list[tuple[subprocess.Popen, Path]]:
    """One worker per share, with its job file; one that cannot be started is left out, warned."""
    workers = []
    for i, share in enumerate(shares):
        job = scratch / f"job{i}.pickle"
        try:
            workers.append((_start_worker(share, job), job))
        except OSError as error:
            warnings.warn(f"no compile worker could be started ({error}); this process "
                          "compiles its part", RuntimeWarning, stacklevel=3)
    return workers


def _wait(worker: subprocess.Popen, job: Path) -> None:
    """Wait for a worker; one that failed leaves its part to this process, with a warning."""
    if worker.wait() != 0:
        err = job.with_suffix(".err").read_text(errors="replace")
        last = err.strip().splitlines()[-1:] or ["no message"]
        warnings.warn(f"a compile worker failed ({last[0]}); this process compiles its part",
                      RuntimeWarning, stacklevel=4)


def _split(jobs: Sequence[Sequence[Call]], processes: int) -> list[list[Call]]:
    """Job i to process i mod `processes`: the caller orders the jobs (largest first)."""
    shares: list[list[Call]] = [[] for _ in range(min(processes, len(jobs)))]
    for i, job in enumerate(jobs):
        shares[i % len(shares)].extend(job)
    return shares


def compile_side_by_side(loop: Any, loop_arguments: tuple, jobs: Sequence[Sequence[Call]]) -> int:
    """Before `loop` first compiles for these arguments: compile its parts on several cores.

    Args:
        loop: The loop's numba dispatcher.
        loop_arguments: The arguments it will be called with.
        jobs: Independent jobs, each a sequence of calls compiled in order in one process (a
            call's callees may come earlier in its job), largest first.

    Returns:
        Worker processes used (0: nothing to do, or only this process).

    Raises:
        ConfigError: If ``HYDFTC_COMPILE_WORKERS`` is not a whole number >= 1.
    """
    processes = worker_count()  # first: a bad setting is an error on a warm cache too
    if (getattr(config, "DISABLE_JIT") or not has_disk_cache(loop)
            or is_compiled(loop, loop_arguments)):
        return 0  # nothing to compile, or nowhere to share what workers would compile
    shares = _split(jobs, processes)
    if len(shares) < 2:
        return 0
    with tempfile.TemporaryDirectory(prefix="hydftc_compile_") as scratch:
        workers = _start_workers(shares[1:], Path(scratch))
        try:
            for call in shares[0]:
                call.function.compile(signature(call))
            for worker, job in workers:
                _wait(worker, job)
        finally:  # interrupted: no worker outlives this call
            for worker, _ in workers:
                if worker.poll() is None:
                    worker.kill()
                    worker.wait()
    return len(workers)


def _resolve(module: str, qualname: str) -> Any:
    """The object `qualname` of `module`."""
    found: Any = importlib.import_module(module)
    for part in qualname.split("."):
        found = getattr(found, part)
    return found


def main(job_file: str) -> int:
    """Worker: compile the calls pickled in `job_file` (see `_job_payload`) into numba's cache."""
    for module, qualname, kinds in pickle.loads(Path(job_file).read_bytes()):
        _resolve(module, qualname).compile(kinds)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
