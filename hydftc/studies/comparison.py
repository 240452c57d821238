"""Comparisons of controllers on one scenario: run in parallel, the reproduction, the figures.

What the ``compare``, ``reproduce``, ``run`` and ``figures`` commands run, callable from Python:
`run_all` runs controllers on a resolved config (one scenario build, worker processes when
jobs > 1), `reproduce` writes the reproduction document (with sensitivity variants and the
section beyond the paper), `run_and_plot` draws Figures 6-14 of fresh runs.

JSON layout of `comparison_json` (tracking metrics in degrees)::

    {"config": <resolved config>, "hydftc_version": "...",
     "controllers": {NAME: {
         "healthy" | "faulty": {"joint1" | "joint2" | ...: {"max", "mean", "std", "rmse"}},
         "detection": {ACTUATOR: {"onset", "detection_time", "delay" [s], "false_alarm",
                                  "status"}},
         "identification": {ACTUATOR: {"absolute", "relative", "mean_relative"} | null},
         "transient_peak": {ACTUATOR: {"onset" [s], "joint1" ... [deg]}},
         "wall_time": s, "real_time_factor": x}},
     "orderings": [{"claim", "measured", "passed"}], "ratio_range": [lo, hi] | null}

`reproduce` adds ``"sensitivity": {TITLE: {"overrides", "controllers"}}`` when it ran any, and
``"beyond"``.

May import the layers up to `results`.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import as_completed
from pathlib import Path
from typing import Any, NamedTuple

from hydftc import __version__
from hydftc.actuators.end_stop import EndStopEvent
from hydftc.analysis.beyond import beyond_json, beyond_the_paper
from hydftc.analysis.metrics import RunMetrics
from hydftc.analysis.paper import is_paper_scenario
from hydftc.analysis.report import cells, check_orderings, ratio_range, reproduction_markdown
from hydftc.compiler import progress as progress_
from hydftc.controllers.names import PAPER_CONTROLLERS as CONTROLLERS
from hydftc.core.atomic import write_atomic
from hydftc.core.errors import ConfigError, HydftcError
from hydftc.core.workers import worker_pool
from hydftc.results.run_result import compile_once, load_run, simulate
from hydftc.simulation import Scenario, build_scenario
from hydftc.simulation.config import load_config, read_toml
from hydftc.simulation.runner import loop_compilations

#: Where `reproduce` writes the reproduction document by default.
DEFAULT_OUT = "docs/reproduction.md"


class RunOutcome(NamedTuple):
    """What a worker sends back: metrics, or the HydftcError that stopped the run.

    Attributes:
        controller: Controller name.
        metrics: The run's metrics (None on error).
        error: The error (None on success).
        elapsed: Wall-clock time of the whole task (build + simulate + metrics) [s].
        compiled: Whether the task compiled the closed loop instead of loading it from cache.
    """

    controller: str
    metrics: RunMetrics | None
    error: HydftcError | None
    elapsed: float
    compiled: bool = False


def load_experiments(path: str) -> dict[str, dict[str, Any]]:
    """Sensitivity experiments from a TOML file.

    The file holds ``[[experiment]]`` tables with ``title`` and ``set`` (dotted-key overrides,
    like ``--set``).

    Args:
        path: The TOML file.

    Returns:
        Title -> dotted-key overrides, in the file's order.

    Raises:
        ConfigError: If the file is unreadable or an entry is malformed.
    """
    data = read_toml(path, "sensitivity experiments")
    experiments: dict[str, dict[str, Any]] = {}
    for k, entry in enumerate(data.get("experiment", [])):
        if set(entry) != {"title", "set"} or not isinstance(entry.get("set"), dict):
            raise ConfigError(
                f"{path}: experiment[{k}] must have exactly the keys 'title' and 'set' "
                f"(a table of dotted-key overrides); got {sorted(entry)}"
            )
        experiments[str(entry["title"])] = dict(entry["set"])
    return experiments


# --------------------------------------------------------------------------- running
def run_controller(
    config: dict, controller: str, backend: str = "compiled", out: str | Path | None = None,
    progress: bool | None = False,
) -> RunMetrics:
    """Build the scenario of `config`, simulate `controller` and compute its metrics.

    Args:
        config: Resolved configuration.
        controller: Registered controller name.
        backend: "compiled" or "python".
        out: Also save the run as the record ``out/<controller>.h5``.
        progress: `hydftc.simulate`'s progress option.

    Returns:
        The run's metrics.
    """
    return run_scenario(build_scenario(config), controller, backend, out, progress)


def run_scenario(
    scenario: Scenario, controller: str, backend: str = "compiled",
    out: str | Path | None = None, progress: bool | None = False,
) -> RunMetrics:
    """`run_controller` on a scenario already built (one build serves every controller).

    End-stop contacts of the run (``simulation.on_limit = "continue"``) are summed up on stderr
    (`warn_end_stops`).
    """
    result = simulate(scenario, controller, backend, progress=progress)
    metrics = result.metrics
    warn_end_stops(controller, result.end_stops)
    if out is not None:
        result.replace(stored_metrics=metrics.to_dict()).save(record_path(out, controller))
    return metrics


def warn_end_stops(controller: str, events: Sequence[EndStopEvent]) -> None:
    """One stderr line summing up a run's end-stop contacts (simulation.on_limit = "continue")."""
    if not events:
        return
    first, deepest = events[0], max(events, key=lambda e: e.penetration)
    print(f"hydftc: warning: {controller}: {len(events)} end-stop contact(s): first "
          f"'{first.actuator}' {first.end} at t = {first.time:.6f} s, deepest "
          f"'{deepest.actuator}' {deepest.end} {deepest.penetration:.3g} beyond the stroke "
          f"end at t = {deepest.time:.6f} s [m; rad for a rotary actuator]", file=sys.stderr,
          flush=True)


def record_path(out: str | Path, controller: str) -> Path:
    """Where ``--out DIR`` puts the record of `controller`: ``DIR/<controller>.h5``."""
    return Path(out) / f"{controller}.h5"


def _worker(scenario: Scenario, controller: str, backend: str,
            out: str | None = None) -> RunOutcome:
    # The scenario is built once, by the parent, and sent (~0.2 MB pickled, milliseconds): a
    # build is a robot load with its checks. The record is written here, in the worker: only
    # the small metrics cross the process boundary (a 100 s trace is ~30 MB to pickle), and the
    # file is on disk before we return.
    start, before = time.perf_counter(), loop_compilations()
    try:
        extra: dict[str, Any] = {} if out is None else {"out": out}
        metrics = run_scenario(scenario, controller, backend, **extra)
    except HydftcError as err:  # sent back as data: the parent re-raises it
        return RunOutcome(controller, None, err, time.perf_counter() - start,
                          loop_compilations() > before)
    return RunOutcome(controller, metrics, None, time.perf_counter() - start,
                      loop_compilations() > before)


def run_outcomes(config: dict, controllers: Sequence[str], backend: str, jobs: int,
                 out: str | None, shown: Any) -> dict[str, RunOutcome]:
    """Every controller's outcome, in-process (jobs 1) or on `jobs` worker processes.

    Args:
        config: Resolved configuration (its scenario is built once, here).
        controllers: Registered controller names.
        backend: "compiled" or "python".
        jobs: Worker processes; 1 runs in-process.
        out: Directory of the records ``out/<controller>.h5`` (None: no records).
        shown: The progress bar (a tqdm object) advanced as the runs finish.

    Returns:
        Controller name -> its `RunOutcome`, in the order the runs finished.
    """
    outcomes: dict[str, RunOutcome] = {}

    def finished(outcome: RunOutcome) -> None:
        outcomes[outcome.controller] = outcome
        shown.set_postfix_str(f"{outcome.controller} {'failed' if outcome.error else 'done'} "
                              f"in {outcome.elapsed:.1f} s")
        shown.update(1)

    scenario = build_scenario(config)  # once: every controller runs on the same scenario
    if jobs == 1:
        for name in controllers:
            finished(_worker(scenario, name, backend, out))
        return outcomes
    # Compile (or load) the kernels here once: the workers then load them from the disk cache
    # (or, forked, find them loaded) instead of compiling the same kernels side by side.
    compile_once([scenario], controllers, backend, not shown.disable)
    with worker_pool(jobs) as pool:  # workers end if this process is killed
        futures = [pool.submit(_worker, scenario, name, backend, out) for name in controllers]
        for future in as_completed(futures):
            finished(future.result())
    return outcomes


def default_jobs(runs: int, cpus: int | None = None) -> int:
    """Worker processes for `runs` runs of a comparison: one per run, or 1 on a single core.

    The runs are CPU-bound and about equally long. With more runs than cores, one process per
    run lets the system share the cores: 3 runs on 2 cores end after about 1.5 run times,
    where one worker per core runs them in rounds (2 run times). On one core they run
    in-process: no fork, no pickling (docs/assumptions.md A92).

    Args:
        runs: Number of runs.
        cpus: Cores; None: ``os.cpu_count()``.
    """
    cpus = (os.cpu_count() or 1) if cpus is None else cpus
    return 1 if cpus <= 1 else max(1, runs)


def run_all(
    config: dict,
    controllers: Sequence[str],
    backend: str = "compiled",
    jobs: int | None = None,
    progress: bool | None = None,
    out: str | Path | None = None,
    label: str = "",
) -> dict[str, RunMetrics]:
    """Run every controller on `config`, in parallel processes when jobs > 1.

    Args:
        config: Resolved configuration.
        controllers: Registered controller names.
        backend: "compiled" or "python".
        jobs: Worker processes; default `default_jobs`. 1 runs in-process.
        progress: Whether to show a progress bar (and the compile notice) on stderr; None:
            only when stderr is a terminal.
        out: Also save each run as the record ``out/<controller>.h5`` (written by the worker).
        label: What the bar is of, e.g. a sensitivity variant's name and its "k/N".

    Returns:
        Controller name -> its metrics, in `controllers` order.

    Raises:
        HydftcError: The first error (in `controllers` order) of any run.
    """
    out = None if out is None else str(out)
    jobs = jobs or default_jobs(len(controllers))
    what = (f"{label}: " if label else "") + (
        f"{', '.join(controllers)} ({config['simulation']['duration']:g} s simulated, "
        f"{jobs} process{'es' if jobs > 1 else ''})")
    with progress_.bar(len(controllers), what, progress) as shown:
        outcomes = run_outcomes(config, controllers, backend, jobs, out, shown)
    return {name: _metrics(outcomes[name]) for name in controllers}


def _metrics(outcome: RunOutcome) -> RunMetrics:
    """The metrics of a finished run, or the error that stopped it, raised."""
    if outcome.error is not None:
        raise outcome.error
    if outcome.metrics is None:
        raise HydftcError(f"{outcome.controller}: the worker returned no metrics")
    return outcome.metrics


def comparison_json(config: Mapping[str, Any], results: Mapping[str, RunMetrics]) -> dict:
    """The JSON document of a comparison (layout in the module docstring).

    The paper's orderings and the ratio to its tables are given on the paper's scenario only
    (`is_paper_scenario`): elsewhere they would compare with numbers of another experiment.
    """
    paper = is_paper_scenario(config)
    span = ratio_range(cells(results)) if paper else None
    return {
        "config": config,
        "hydftc_version": __version__,
        "controllers": {name: m.to_dict() for name, m in results.items()},
        "orderings": [c.to_dict() for c in check_orderings(results)] if paper else [],
        "ratio_range": None if span is None else list(span),
    }


def write_json(path: str, document: Mapping[str, Any]) -> None:
    """Write `document` as indented JSON, atomically."""
    write_atomic(path, json.dumps(document, indent=2) + "\n")


def reproduce(
    config_path: str,
    out: str = DEFAULT_OUT,
    extra_configs: Mapping[str, Mapping[str, Any]] | None = None,
    *,
    overrides: Mapping[str, Any] | None = None,
    json_path: str | None = None,
    jobs: int | None = None,
    backend: str = "compiled",
    command: str | None = None,
    progress: bool | None = None,
    beyond: Sequence[tuple[str, Path]] = (),
) -> dict[str, RunMetrics]:
    """Run the comparison (and sensitivity experiments) and write the reproduction document.

    Args:
        config_path: The scenario TOML file.
        out: Markdown file to write.
        extra_configs: Sensitivity experiments: title -> dotted-key overrides applied on top of
            `overrides`, e.g. {"controller period 1 ms": {"simulation.controller_period": 1e-3}}.
        overrides: Dotted-key overrides of the main comparison (``--set``).
        json_path: Also write the JSON document here.
        jobs: Worker processes per comparison.
        backend: "compiled" or "python".
        command: Command line shown in the document's header.
        progress: Whether to show progress bars on stderr (None: on a terminal only).
        beyond: Further scenarios (title, file) of the section "beyond the paper"
            (`hydftc.analysis.beyond`), which always covers the main scenario.

    Returns:
        The main comparison's metrics.
    """
    overrides = dict(overrides or {})
    config = load_config(config_path, overrides)
    variants = extra_configs or {}
    count = len(variants) + 1
    results = run_all(config, CONTROLLERS, backend, jobs, progress,
                      label=f"[1/{count}] main comparison")
    sensitivity, documents = {}, {}
    for k, (title, extra) in enumerate(variants.items(), start=2):
        variant = load_config(config_path, {**overrides, **extra})
        sensitivity[title] = run_all(variant, CONTROLLERS, backend, jobs, progress,
                                     label=f"[{k}/{count}] {title}")
        documents[title] = {"overrides": dict(extra),
                            **comparison_json(variant, sensitivity[title])}
    section = beyond_the_paper(config, results, str(config_path), beyond,
                               lambda c, names: run_all(c, names, backend, jobs, progress))
    text = reproduction_markdown(
        results, config, command=command or f"hydftc reproduce {config_path} --out {out}",
        config_path=str(config_path), version=__version__, sensitivity=sensitivity,
        sensitivity_overrides=extra_configs, beyond=section,
    )
    write_atomic(out, text)
    if json_path:
        document = comparison_json(config, results)
        if documents:
            document["sensitivity"] = documents
        document["beyond"] = beyond_json(section)
        write_json(json_path, document)
    return results


def run_and_plot(
    config: dict,
    controllers: Sequence[str],
    out: str | Path,
    *,
    formats: Sequence[str] = ("png",),
    shown: Sequence[str] | None = None,
    jobs: int | None = None,
    backend: str = "compiled",
    progress: bool | None = None,
) -> list[Path]:
    """Run `controllers` on `config` and draw Figures 6-14 of the runs in `out`.

    The runs' records live in a temporary directory, deleted afterwards.

    Args:
        config: Resolved configuration.
        controllers: Registered controller names to run.
        out: Directory for the figures (created if needed).
        formats: Figure file formats, e.g. ("png",) or ("png", "pdf").
        shown: Whose runs every figure shows; None: every run in Figures 6, 7 and 14, the
            proposed controller's in Figures 8-13 (`hydftc.visualisation.plots.figure`).
        jobs: Worker processes; default `default_jobs`.
        backend: "compiled" or "python".
        progress: Whether to show a progress bar on stderr (None: on a terminal only).

    Returns:
        The files written, figure by figure, format by format.
    """
    from hydftc.visualisation.plots import plot_records  # lazy: matplotlib

    with tempfile.TemporaryDirectory(prefix="hydftc-figures-") as records_dir:
        run_all(config, controllers, backend, jobs, progress, out=records_dir)
        records = [load_run(record_path(records_dir, name)) for name in controllers]
        return plot_records(records, out, formats=formats, controllers=shown)


__all__ = ["DEFAULT_OUT", "RunOutcome", "comparison_json", "default_jobs", "load_experiments",
           "record_path", "reproduce", "run_all", "run_and_plot", "run_controller",
           "run_outcomes", "run_scenario", "warn_end_stops", "write_json"]
