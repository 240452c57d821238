"""Running a study: local worker processes by default, a Dask cluster when asked; resumable.

Design:
    * One task per run: `execute_run` builds the scenario, simulates and computes the metrics,
      and returns a small JSON-ready record; it catches every exception, so a failed run is data
      (status "failed" with its error) and never stops the study.
    * The parent process writes each record as ``DIR/runs/<id>.json`` (atomic, fsync'd) as soon
      as it arrives, so workers need no access to DIR (a remote Dask cluster can run them) and a
      killed sweep loses at most the runs in flight. A run whose file exists is not submitted
      again; the table is rebuilt from the files after every sweep, interrupted or not.
    * Locally, a `concurrent.futures.ProcessPoolExecutor` (standard library, nothing to start or
      configure, keeps Dask an optional extra; numba's on-disk cache makes each worker's start
      about two seconds, paid once per worker). With ``scheduler``, a `distributed.Client`
      connected to that existing cluster. Both go through the same bounded submission window
      (a few runs per worker in flight), so Ctrl-C cancels what has not started.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import socket
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import IO, Any, NamedTuple

from hydftc import __version__
from hydftc.compiler.progress import bar, resolve
from hydftc.core.errors import ConfigError, HydftcError
from hydftc.core.workers import worker_pool
from hydftc.studies.sweep.diagnosis import diagnose_run
from hydftc.studies.sweep.results import (
    STATUS_FAILED,
    STATUS_OK,
    STUDY_FILE,
    finished_ids,
    load_runs,
    write_json_atomic,
    write_run,
    write_table,
)
from hydftc.studies.sweep.study import Run, Study

#: Runs kept in flight per worker: enough to keep each busy while results are written.
IN_FLIGHT_PER_WORKER = 2
#: Minimum seconds between two progress lines when stderr is not a terminal.
PROGRESS_INTERVAL = 5.0


class WorkerError(HydftcError, RuntimeError):
    """The execution engine itself failed (a worker process died, the pool broke)."""


class SweepSummary(NamedTuple):
    """What one `run_sweep` call did.

    Attributes:
        total: Runs in the study.
        skipped: Runs whose result file already existed (not redone).
        executed: Ids of the runs finished by this call, in completion order.
        failed: How many of `executed` failed.
        wall_time: Wall-clock time of this call [s].
        tables: The table files written.
    """

    total: int
    skipped: int
    executed: tuple[str, ...]
    failed: int
    wall_time: float
    tables: tuple[Path, ...]


# --------------------------------------------------------------------------- one run
def execute_run(run: Run, backend: str = "compiled") -> dict[str, Any]:
    """Simulate one run and return its result record (never raises for a failed run).

    Args:
        run: The expanded run (a run with `Run.error` is recorded as failed, not simulated).
        backend: "compiled" or "python" closed loop.

    Returns:
        The record written as ``runs/<id>.json`` (layout in `hydftc.studies.sweep.results`).
    """
    start = time.perf_counter()
    metrics, error, error_type = None, run.error, "ConfigError" if run.error else None
    if error is None:
        try:
            metrics = _simulate_metrics(run, backend)
        except Exception as err:  # any failure is this run's result, not the study's
            error, error_type = str(err) or repr(err), type(err).__name__
    return _record(run, metrics, error, error_type, time.perf_counter() - start)


def _simulate_metrics(run: Run, backend: str) -> dict[str, Any]:
    from hydftc.results.run_result import simulate
    from hydftc.simulation import build_scenario

    if run.config is None:  # not reached: execute_run records such a run's error
        raise ConfigError(f"run {run.id} has no valid configuration: {run.error}")
    scenario = build_scenario(run.config)
    result = simulate(scenario, run.controller, backend)
    metrics = result.metrics.to_dict()
    if run.diagnosers:
        metrics["diagnosis"] = diagnose_run(result.trace, scenario.robot, run.config,
                                            run.diagnosers)
    return metrics


def compile_before_workers(runs: Sequence[Run], backend: str, enabled: bool | None) -> None:
    """Compile the loop and each robot's kernels here once, before local workers start.

    The workers then load the machine code from numba's disk cache instead of compiling the
    same kernels side by side (see `hydftc.results.run_result.compile_once`). A run whose scenario
    cannot
    be built is left to its worker, which records the error as that run's result.
    """
    from hydftc.results.run_result import compile_once
    from hydftc.simulation import build_scenario

    robots: dict[str, Run] = {}
    for run in runs:
        if run.config is not None:  # an invalid combination is recorded by its worker
            robots.setdefault(run.config["robot"]["urdf"], run)
    controllers = list(dict.fromkeys(r.controller for r in runs))
    for config in (run.config for run in robots.values() if run.config is not None):
        with contextlib.suppress(HydftcError):
            compile_once([build_scenario(config)], controllers, backend, enabled)


def _record(run: Run, metrics: dict | None, error: str | None, error_type: str | None,
            wall: float) -> dict[str, Any]:
    return {
        "id": run.id, "index": run.index, "controller": run.controller,
        "values": dict(run.values), "status": STATUS_FAILED if error else STATUS_OK,
        "error": error, "error_type": error_type, "metrics": metrics, "wall_time": wall,
        "config": run.config, "host": f"{socket.gethostname()}:{os.getpid()}",
        "hydftc_version": __version__,
    }


# --------------------------------------------------------------------------- engines
def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


class _Serial:
    """In-process execution, one run at a time (jobs = 1)."""

    slots = 1
    description = "in this process"

    def submit(self, run: Run, backend: str) -> Future:
        future: Future = Future()
        future.set_result(execute_run(run, backend))
        return future

    def wait(self, pending: set) -> tuple[set, set]:
        return set(pending), set()

    def close(self, pending: set) -> None:
        pass


class _LocalPool:
    """A ProcessPoolExecutor of `jobs` worker processes, which end if this process is killed."""

    def __init__(self, jobs: int) -> None:
        # Ctrl-C reaches the whole process group: the parent handles it and stops the workers.
        self.pool = worker_pool(jobs, ignore_interrupt=True)
        self.slots = IN_FLIGHT_PER_WORKER * jobs
        self.description = f"on {jobs} local process{'es' if jobs > 1 else ''}"

    def submit(self, run: Run, backend: str) -> Future:
        return self.pool.submit(execute_run, run, backend)

    def wait(self, pending: set) -> tuple[set, set]:
        done, rest = wait(pending, return_when=FIRST_COMPLETED)
        return done, rest

    def close(self, pending: set) -> None:
        if not pending:
            self.pool.shutdown(wait=True)
            return
        # Interrupted: drop queued runs and stop the running ones now (their files are not
        # written, so a rerun does them). Python >= 3.14 has terminate_workers().
        terminate = getattr(self.pool, "terminate_workers", None)
        if terminate is not None:
            terminate()
            return
        processes = list((getattr(self.pool, "_processes", None) or {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            with contextlib.suppress(Exception):
                process.terminate()


class _Dask:
    """An existing Dask cluster, through `distributed.Client(address)`."""

    def __init__(self, address: str, jobs: int | None) -> None:
        try:
            import distributed  # lazy: the `dist` extra
        except ImportError as err:
            raise WorkerError(
                f"--scheduler needs Dask distributed ({err}); pip install 'hydftc[dist]'"
            ) from None
        self.distributed = distributed
        try:
            self.client = distributed.Client(address, timeout="20s")
        except (OSError, TimeoutError) as err:
            raise WorkerError(f"cannot connect to the Dask scheduler {address!r}: {err}") from None
        threads = sum(self.client.nthreads().values())
        self.slots = jobs or max(IN_FLIGHT_PER_WORKER, IN_FLIGHT_PER_WORKER * threads)
        self.description = f"on the Dask cluster {address} ({threads} worker threads)"

    def submit(self, run: Run, backend: str) -> Any:
        return self.client.submit(execute_run, run, backend, pure=False,
                                  key=f"hydftc-run-{run.id}-{time.time_ns()}")

    def wait(self, pending: set) -> tuple[set, set]:
        done, rest = self.distributed.wait(list(pending), return_when="FIRST_COMPLETED")
        return set(done), set(rest)

    def close(self, pending: set) -> None:
        with contextlib.suppress(Exception):
            if pending:
                self.client.cancel(list(pending))
        self.client.close()


def _engine(scheduler: str | None, jobs: int | None, todo: int) -> Any:
    if scheduler:
        return _Dask(scheduler, jobs)
    jobs = max(1, min(jobs or os.cpu_count() or 1, todo))
    return _Serial() if jobs == 1 else _LocalPool(jobs)


# --------------------------------------------------------------------------- progress
class Progress:
    """Done / failed / remaining and the estimated time left, on a stream (stderr).

    On a terminal a tqdm bar (`hydftc.compiler.progress`); otherwise a line is printed at most every
    `PROGRESS_INTERVAL` seconds, and always for the last run.
    """

    def __init__(self, todo: int, stream: IO[str] | None = None, enabled: bool = True) -> None:
        self.todo, self.done, self.failed = todo, 0, 0
        self.stream = stream or sys.stderr
        self.enabled = enabled and todo > 0
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = self.last = time.perf_counter()
        self.bar = bar(todo, "sweep", True) if self.enabled and self.tty else None

    def update(self, record: dict) -> None:
        """Count one finished run and redraw."""
        self.done += 1
        self.failed += record["status"] == STATUS_FAILED
        now = time.perf_counter()
        if self.bar is not None:
            self.bar.set_postfix_str(f"{self.failed} failed")
            self.bar.update(1)
            return
        if not self.enabled or (self.done < self.todo and now - self.last < PROGRESS_INTERVAL):
            return
        self.last = now
        elapsed = now - self.start
        remaining = self.todo - self.done
        eta = elapsed / self.done * remaining
        print(f"hydftc: sweep {self.done}/{self.todo} done ({self.failed} failed), "
              f"{remaining} remaining, elapsed {_clock(elapsed)}, left ~{_clock(eta)}",
              file=self.stream, flush=True)

    def close(self) -> None:
        """End the bar."""
        if self.bar is not None:
            self.bar.close()


def _clock(seconds: float) -> str:
    seconds = round(seconds)
    return f"{seconds // 3600:d}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


# --------------------------------------------------------------------------- the sweep
def study_document(study: Study, runs: Sequence[Run]) -> dict[str, Any]:
    """``DIR/study.json``: the study's source and its expanded runs."""
    return {
        "name": study.name, "description": study.description, "study_file": str(study.path),
        "base": str(study.base), "seed": study.seed, "overrides": dict(study.overrides),
        "axes": [{"key": a.key, "values": list(a.values), "group": a.group} for a in study.axes],
        "diagnosers": {name: dict(params) for name, params in study.diagnosers.items()},
        "runs": [{"id": r.id, "index": r.index, "controller": r.controller,
                  "values": dict(r.values), "invalid": r.error} for r in runs],
        "hydftc_version": __version__,
    }


def run_sweep(
    study: Study,
    out: str | Path,
    *,
    runs: Sequence[Run] | None = None,
    scheduler: str | None = None,
    jobs: int | None = None,
    backend: str = "compiled",
    progress: bool | None = True,
    stream: IO[str] | None = None,
    on_result: Callable[[dict], None] | None = None,
) -> SweepSummary:
    """Run every run of `study` that has no result file under `out` yet; rebuild the table.

    Args:
        study: The loaded study.
        out: Sweep directory (created).
        runs: The expanded runs (default: ``study.expand()``).
        scheduler: Address of a Dask scheduler; None runs on local processes.
        jobs: Local worker processes (default: the CPU count; 1 runs in this process), or with
            `scheduler` the most runs in flight (default: twice the cluster's threads).
        backend: "compiled" or "python".
        progress: Whether to print the start line and progress on `stream` (None: only if it
            is a terminal).
        stream: Where progress goes (default: stderr).
        on_result: Called with each record after its file is written.

    Raises:
        KeyboardInterrupt: After the runs finished so far are saved and the table rebuilt.
        WorkerError: If the engine fails (the results so far are kept).
    """
    start = time.perf_counter()
    out = Path(out)
    stream = stream or sys.stderr
    progress = resolve(progress, stream)
    runs = tuple(study.expand() if runs is None else runs)
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / STUDY_FILE, study_document(study, runs))
    done_before = finished_ids(out)
    todo = [r for r in runs if r.id not in done_before]
    invalid = [r for r in todo if r.error is not None]
    valid = [r for r in todo if r.error is None]
    engine = _engine(scheduler, jobs, len(valid)) if valid else _Serial()
    if isinstance(engine, _LocalPool):
        compile_before_workers(valid, backend, progress)
    if progress:
        print(f"hydftc: sweep {study.name}: {len(runs)} runs, {len(runs) - len(todo)} already "
              f"done, {len(todo)} to run ({len(invalid)} invalid) {engine.description}",
              file=stream, flush=True)
    bar = Progress(len(todo), stream, progress)
    executed: list[str] = []
    failed = 0

    def finish(record: dict) -> None:
        nonlocal failed
        write_run(out, record)
        executed.append(record["id"])
        failed += record["status"] == STATUS_FAILED
        bar.update(record)
        if on_result is not None:
            on_result(record)

    pending: set = set()
    owner: dict[Any, Run] = {}
    queue = iter(valid)
    # SIGTERM (kill) stops the sweep like Ctrl-C: the runs in flight are dropped, the rest kept.
    previous = None
    with contextlib.suppress(ValueError):  # not the main thread: leave signals alone
        previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        for run in invalid:
            finish(execute_run(run, backend))
        _fill(engine, queue, pending, owner, backend)
        while pending:
            done, pending = engine.wait(pending)
            for future in done:
                finish(_collect(future, owner.pop(future)))
            _fill(engine, queue, pending, owner, backend)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        bar.close()
        engine.close(pending)
        tables = write_table(out, load_runs(out, [r.id for r in runs]))
    return SweepSummary(len(runs), len(runs) - len(todo), tuple(executed), failed,
                        time.perf_counter() - start, tuple(tables))


def _fill(engine: Any, queue: Iterable[Run], pending: set, owner: dict, backend: str) -> None:
    while len(pending) < engine.slots:
        run = next(queue, None)  # type: ignore[call-overload]
        if run is None:
            return
        future = engine.submit(run, backend)
        owner[future] = run
        pending.add(future)


def _collect(future: Any, run: Run) -> dict:
    """The record of a finished future; an engine-level failure of one run becomes its error."""
    try:
        return future.result()
    except BrokenProcessPool as err:
        raise WorkerError(
            f"a worker process died while running {run.id} ({err}); the finished runs are "
            "saved, rerun the same command to resume"
        ) from None
    except Exception as err:  # e.g. Dask's KilledWorker: this run took its worker down
        return _record(run, None, f"{type(err).__name__}: {err}", type(err).__name__, math.nan)
