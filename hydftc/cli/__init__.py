"""The ``hydftc`` console script: run, compare, reproduce, plot, figures, sweep, report.

Commands::

    hydftc run CONFIG --controller NAME [--backend compiled|python] [--json PATH] [--out DIR]
               [--set K=V ...]
    hydftc compare CONFIG [--controllers proposed,bc2,bca] [--jobs N] [--backend B]
                   [--json PATH] [--out DIR] [--set K=V ...]
    hydftc reproduce CONFIG [--out docs/reproduction.md] [--json PATH] [--jobs N] [--set K=V ...]
    hydftc plot RECORD... --out DIR [--formats png,pdf]
    hydftc figures CONFIG --out DIR [--controllers A,B] [--formats png] [--jobs N] [--set K=V ...]
    hydftc sweep STUDY --out DIR [--scheduler ADDRESS] [--jobs N] [--backend B] [--dry-run]
    hydftc report DIR [--out DIR/report] [--rmse-limit DEG]
    hydftc isolability ROBOT [--config CONFIG] [--unknown-load] [--out FILE]

``run --out DIR`` and ``compare --out DIR`` also save each run as the HDF5 record
``DIR/<controller>.h5`` (layout in `hydftc.results.record`); ``plot`` draws Figures 6-14 from
records
(`hydftc.visualisation.plots`); ``figures`` does both for the paper's figures
(``hydftc figures configs/paper_fig.toml --out docs/figures`` regenerates docs/figures/).

``sweep`` expands a study file (format in `hydftc.studies.sweep.study`) into runs, prints their
number,
and runs those without a result file ``DIR/runs/<id>.json`` on local processes, or on the Dask
cluster at ``--scheduler``; it then rebuilds ``DIR/results.parquet`` / ``.csv``. A failed run is
recorded, not fatal (exit 0); Ctrl-C keeps what finished (exit 130) and the same command
resumes. ``--dry-run`` lists the runs (id and swept values) and runs nothing. ``report`` draws
the summary figures and ``README.md`` of a sweep directory (`hydftc.studies.sweep.report`).

``--set KEY=VALUE`` parses VALUE as TOML (``--set simulation.duration=2.0``,
``--set 'metrics.healthy_window=[0.5, 1.0]'``); a bare word that is not TOML is taken as a
string (``--set disturbances.matched.interpretation=force_rate``).

JSON layout (``--json``, written atomically; tracking metrics in degrees)::

    {"config": <resolved config>, "hydftc_version": "...",
     "controllers": {NAME: {
         "healthy" | "faulty": {"joint1" | "joint2" | ...: {"max", "mean", "std", "rmse"}},
         "detection": {ACTUATOR: {"onset", "detection_time", "delay" [s], "false_alarm",
                                  "status"}},
         "identification": {ACTUATOR: {"absolute", "relative", "mean_relative"} | null},
         "transient_peak": {ACTUATOR: {"onset" [s], "joint1" ... [deg]}},
         "wall_time": s, "real_time_factor": x}},
     "orderings": [{"claim", "measured", "passed"}], "ratio_range": [lo, hi] | null}

``reproduce`` adds ``"sensitivity": {TITLE: {"overrides", "controllers"}}`` when it ran any.

Exit codes: 0 success, 1 simulation failure (`SimulationError`) or an I/O error, 2 bad input
(missing file, invalid config or ``--set``, unknown controller). Errors print one line
``hydftc: error: <message>`` on stderr.

One module per command over shared argument validators; no study logic lives here. May
import every layer.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import sys
import tempfile
import time
import tomllib
from collections.abc import Mapping, Sequence
from concurrent.futures import as_completed
from pathlib import Path
from typing import Any, NamedTuple, NoReturn

from hydftc import __version__
from hydftc.actuators.end_stop import EndStopEvent
from hydftc.analysis.beyond import beyond_json, beyond_the_paper, load_beyond
from hydftc.analysis.metrics import RunMetrics
from hydftc.analysis.paper import CONTROLLERS, is_paper_scenario
from hydftc.analysis.report import (
    cells,
    check_orderings,
    comparison_text,
    faults_text,
    ratio_range,
    reproduction_markdown,
    tables_text,
)
from hydftc.cli.isolability import add_isolability_command
from hydftc.compiler import progress as progress_
from hydftc.controllers.registry import registry
from hydftc.core.atomic import check_writable, write_atomic
from hydftc.core.errors import ConfigError, HydftcError, SimulationError
from hydftc.core.workers import worker_pool
from hydftc.model import load_robot
from hydftc.results.run_result import compile_once, load_run, simulate
from hydftc.simulation import BACKENDS, Scenario, build_scenario
from hydftc.simulation.config import load_config, read_toml
from hydftc.simulation.runner import loop_compilations
from hydftc.studies.calibration import add_calibrate_command
from hydftc.studies.convergence import add_convergence_command

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
#: Exit code of a command whose output pipe was closed by its reader (128 + SIGPIPE, as a
#: shell reports a process killed by SIGPIPE).
EXIT_BROKEN_PIPE = 141
DEFAULT_OUT = "docs/reproduction.md"
#: Figure file formats of ``plot`` / ``figures`` (matplotlib savefig formats).
PLOT_FORMATS = ("png", "pdf", "svg")
#: The command whose module imports meshcat, and its line in ``hydftc --help``.
REPLAY = "replay"
REPLAY_HELP = "replay a run record in meshcat"
# A --set value that is not TOML but matches this is taken as a bare string.
_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")


class UsageError(ConfigError):
    """Invalid command-line input (exit code 2)."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``hydftc: error: <message>``."""

    def error(self, message: str) -> NoReturn:  # noqa: D102 (argparse API)
        command = self.prog.removeprefix("hydftc").strip()
        where = f"{command}: " if command else ""
        self.exit(EXIT_USAGE, f"hydftc: error: {where}{message}\n")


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


# --------------------------------------------------------------------------- overrides
def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` -> (KEY, VALUE parsed as TOML).

    Raises:
        UsageError: If there is no "=", the key is empty or VALUE is not valid TOML.
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or not all(part for part in key.split(".")):
        raise UsageError(f"--set {text!r} must look like KEY=VALUE, e.g. simulation.duration=2.0")
    try:
        return key, tomllib.loads(f"value = {raw.strip()}")["value"]
    except (tomllib.TOMLDecodeError, RecursionError) as err:
        if _BARE_WORD.fullmatch(raw.strip()):
            return key, raw.strip()
        raise UsageError(f"--set {text!r}: VALUE is not valid TOML ({err})") from None


def parse_overrides(items: Sequence[str] | None) -> dict[str, Any]:
    """All ``--set`` items as a dotted-key override mapping (later items win)."""
    return dict(parse_override(item) for item in items or ())


def load_experiments(path: str) -> dict[str, dict[str, Any]]:
    """Sensitivity experiments from a TOML file.

    The file holds ``[[experiment]]`` tables with ``title`` and ``set`` (dotted-key overrides,
    like ``--set``).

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


def parse_names(text: str) -> list[str]:
    """"proposed,bc2" -> ["proposed", "bc2"] (names of runs to show; not checked here).

    Raises:
        UsageError: If the list is empty.
    """
    names = list(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    if not names:
        raise UsageError(f"--controllers {text!r} names no controller")
    return names


def _shown(args: argparse.Namespace) -> bool | None:
    """Progress of a command: never with ``--quiet``, else only on a terminal (None)."""
    return False if getattr(args, "quiet", False) else None


def parse_controllers(text: str) -> list[str]:
    """"proposed,bc2" -> ["proposed", "bc2"], checked against the registry.

    Raises:
        UsageError: If the list is empty.
        RegistryError: On an unknown name (the message lists the registered ones).
    """
    names = parse_names(text)
    for name in names:
        registry.factory(name)
    return names


# --------------------------------------------------------------------------- running
def run_controller(
    config: dict, controller: str, backend: str = "compiled", out: str | Path | None = None,
    progress: bool | None = False,
) -> RunMetrics:
    """Build the scenario of `config`, simulate `controller` and compute its metrics.

    With `out`, the run is also saved as the record ``out/<controller>.h5``; `progress` is
    `hydftc.simulate`'s.
    """
    return run_scenario(build_scenario(config), controller, backend, out, progress)


def run_scenario(
    scenario: Scenario, controller: str, backend: str = "compiled",
    out: str | Path | None = None, progress: bool | None = False,
) -> RunMetrics:
    """`run_controller` on a scenario already built (one build serves every controller)."""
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


def _outcomes(config: dict, controllers: Sequence[str], backend: str, jobs: int,
              out: str | None, shown: Any) -> dict[str, RunOutcome]:
    """Every controller's outcome, in-process (jobs 1) or on `jobs` worker processes."""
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

    Raises:
        HydftcError: The first error (in `controllers` order) of any run.
    """
    out = None if out is None else str(out)
    jobs = jobs or default_jobs(len(controllers))
    what = (f"{label}: " if label else "") + (
        f"{', '.join(controllers)} ({config['simulation']['duration']:g} s simulated, "
        f"{jobs} process{'es' if jobs > 1 else ''})")
    with progress_.bar(len(controllers), what, progress) as shown:
        outcomes = _outcomes(config, controllers, backend, jobs, out, shown)
    return {name: _metrics(outcomes[name]) for name in controllers}


def _metrics(outcome: RunOutcome) -> RunMetrics:
    """The metrics of a finished run, or the error that stopped it, raised."""
    if outcome.error is not None:
        raise outcome.error
    if outcome.metrics is None:
        raise HydftcError(f"{outcome.controller}: the worker returned no metrics")
    return outcome.metrics


def comparison_json(config: Mapping[str, Any], results: Mapping[str, RunMetrics]) -> dict:
    """The ``--json`` document of a comparison (layout in the module docstring)."""
    span = ratio_range(cells(results))
    return {
        "config": config,
        "hydftc_version": __version__,
        "controllers": {name: m.to_dict() for name, m in results.items()},
        "orderings": [c.to_dict() for c in check_orderings(results)],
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


# --------------------------------------------------------------------------- commands
def check_outputs(directories: Sequence[str | None] = (), files: Sequence[str | None] = ()) -> None:
    """Fail before any simulation if an output could not be written (`check_writable`)."""
    for directory in directories:
        if directory:
            check_writable(directory, directory=True)
    for path in files:
        if path:
            check_writable(path)


def valve_groups_text(config: dict) -> str:
    """A line naming the robot's valve groups and their cylinders, or "" if it has none.

    The tables name a group by its valve: its cylinders share one pressure pair, so a fault of
    either is detected and identified on the group (docs/assumptions.md A104).
    """
    robot = load_robot(config["robot"]["urdf"])
    labels = [label for label, group in zip(robot.valves.labels(robot.cylinders),
                                            robot.valves.members, strict=True) if len(group) > 1]
    if not labels:
        return ""
    return ("\nvalve groups (one pressure pair each: a fault of one of its cylinders is detected "
            "and identified on the group, docs/assumptions.md A104): " + "; ".join(labels))


def _cmd_run(args: argparse.Namespace) -> int:
    config = load_config(args.config, parse_overrides(args.set))
    registry.factory(args.controller)
    check_outputs([args.out], [args.json])
    metrics = run_controller(config, args.controller, args.backend, out=args.out,
                             progress=_shown(args))
    results = {args.controller: metrics}
    print(tables_text(results, with_paper=is_paper_scenario(config)))
    print()
    print(faults_text(results))
    if groups := valve_groups_text(config):
        print(groups)
    print(f"\nreal-time factor: {metrics.real_time_factor:.3g} "
          f"(wall time {metrics.wall_time:.2f} s)")
    if args.json:
        write_json(args.json, comparison_json(config, results))
    if args.out:
        print(f"wrote {record_path(args.out, args.controller)}")
    return EXIT_OK


def _cmd_compare(args: argparse.Namespace) -> int:
    config = load_config(args.config, parse_overrides(args.set))
    controllers = parse_controllers(args.controllers)
    check_outputs([args.out], [args.json])
    results = run_all(config, controllers, args.backend, args.jobs, _shown(args), out=args.out)
    if not is_paper_scenario(config):
        print("note: duration, windows or fault onsets differ from the paper's Tables 3-6 "
              "scenario; ratios to the paper are indicative only\n")
    print(comparison_text(results))
    print("\nreal-time factor: " + ", ".join(
        f"{n} {m.real_time_factor:.3g}" for n, m in results.items()))
    if args.json:
        write_json(args.json, comparison_json(config, results))
    if args.out:
        print("wrote " + ", ".join(str(record_path(args.out, n)) for n in controllers))
    return EXIT_OK


def _cmd_plot(args: argparse.Namespace) -> int:
    from hydftc.visualisation.plots import (
        plot_records,  # lazy: matplotlib only for plotting commands
    )

    formats = parse_formats(args.formats)
    check_outputs([args.out])
    chosen = parse_names(args.controllers) if args.controllers else None
    records = [load_run(path) for path in args.records]
    written = plot_records(records, args.out, formats=formats, controllers=chosen)
    print(f"wrote {len(written)} files to {args.out}")
    return EXIT_OK


def _cmd_figures(args: argparse.Namespace) -> int:
    from hydftc.visualisation.plots import plot_records

    config = load_config(args.config, parse_overrides(args.set))
    explicit = args.controllers is not None
    controllers = parse_controllers(args.controllers or ",".join(CONTROLLERS))
    formats = parse_formats(args.formats)
    check_outputs([args.out])
    with tempfile.TemporaryDirectory(prefix="hydftc-figures-") as records_dir:
        run_all(config, controllers, args.backend, args.jobs, _shown(args), out=records_dir)
        records = [load_run(record_path(records_dir, name)) for name in controllers]
        written = plot_records(records, args.out, formats=formats,
                               controllers=controllers if explicit else None)
    print(f"wrote {len(written)} files to {args.out}")
    return EXIT_OK


def parse_formats(text: str) -> tuple[str, ...]:
    """"png,pdf" -> ("png", "pdf").

    Raises:
        UsageError: If a format is not one of `PLOT_FORMATS` or none is given.
    """
    formats = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in formats if f not in PLOT_FORMATS]
    if bad or not formats:
        raise UsageError(f"--formats {text!r}: allowed formats are {', '.join(PLOT_FORMATS)}")
    return formats


def _cmd_reproduce(args: argparse.Namespace) -> int:
    extra = load_experiments(args.sensitivity) if args.sensitivity else None
    check_outputs(files=[args.out, args.json])
    reproduce(args.config, args.out, extra, overrides=parse_overrides(args.set),
              json_path=args.json,
              jobs=args.jobs, backend=args.backend, command=args.command_line,
              progress=_shown(args),
              beyond=load_beyond(args.sensitivity) if args.sensitivity else ())
    print(f"wrote {args.out}" + (f" and {args.json}" if args.json else ""))
    return EXIT_OK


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
                            jobs=args.jobs, backend=args.backend, progress=_shown(args))
    except WorkerError as err:
        return _fail(str(err), EXIT_FAILURE)
    except KeyboardInterrupt:
        return _fail(f"interrupted; finished runs are saved in {args.out}/runs, rerun the same "
                     "command to resume", EXIT_INTERRUPTED)
    print(f"ran {len(summary.executed)} runs ({summary.failed} failed), skipped "
          f"{summary.skipped} already done, in {summary.wall_time:.1f} s; wrote "
          + ", ".join(str(p) for p in summary.tables))
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from hydftc.studies.sweep.report import RMSE_LIMIT, read_study, write_report  # lazy: matplotlib

    command = args.command_line
    study = read_study(Path(args.dir))
    if study:
        source = Path(str(study.get("study_file", "")))
        with_cwd = source.relative_to(Path.cwd()) if source.is_relative_to(Path.cwd()) else source
        command = f"hydftc sweep {with_cwd} --out {args.dir} && {command}"
    limit = RMSE_LIMIT if args.rmse_limit is None else args.rmse_limit
    written = write_report(args.dir, args.out, limit, command=command)
    print(f"wrote {len(written)} files to {written[-1].parent}")
    return EXIT_OK


def _cmd_cache(args: argparse.Namespace) -> int:
    from hydftc.compiler.cfuncs import cached_kernel_files, clear_kernel_cache, kernel_directory

    if args.clear:
        print(f"removed {clear_kernel_cache()} files from {kernel_directory()}")
        return EXIT_OK
    files = cached_kernel_files()
    sources = [f for f in files if f.suffix == ".py"]
    size = sum(f.stat().st_size for f in files) / 1e6
    print(f"{kernel_directory()}: {len(sources)} generated kernels, "
          f"{len(files)} files, {size:.1f} MB")
    return EXIT_OK


def _positive(cast: type, what: str):
    """An argparse type: `cast` the text and require a value > 0, else name what is allowed."""

    def parse(text: str):
        try:
            value = cast(text)
        except ValueError:
            value = 0
        if not value > 0:
            raise argparse.ArgumentTypeError(f"{text!r} must be a positive {what}")
        return value

    return parse


_positive_float = _positive(float, "number")
_positive_int = _positive(int, "integer")


def _common(parser: argparse.ArgumentParser, json_help: str) -> None:
    parser.add_argument("config", metavar="CONFIG", help="scenario TOML file")
    parser.add_argument("--backend", choices=BACKENDS, default="compiled",
                        help="closed-loop implementation (default: compiled)")
    parser.add_argument("--json", metavar="PATH", help=json_help)
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                        help="override a config value; VALUE is TOML (repeatable)")
    _quiet(parser)


def _quiet(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar or compile notice (they are shown only on a "
                        "terminal anyway)")


def _command_word(argv: Sequence[str] | None) -> str | None:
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
        command: The command that will be parsed (`_command_word` of the arguments); a command
            with heavy imports (``replay``) is defined in full only when it is this one. The
            default defines every command in full.
    """
    parser = _Parser(prog="hydftc", description="Hydraulic manipulator FTC simulations.")
    parser.add_argument("--version", action="version", version=f"hydftc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    jobs_help = "worker processes (default: one per controller; 1 on a single core)"

    run = sub.add_parser("run", help="run one controller", description="Run one controller "
                         "and print its metrics (against the paper on the paper's scenario).")
    _common(run, "write the metrics as JSON")
    run.add_argument("--controller", required=True, metavar="NAME", help="registered controller")
    run.add_argument("--out", metavar="DIR", help="also save the run as DIR/<controller>.h5")
    run.set_defaults(handler=_cmd_run)

    compare = sub.add_parser("compare", help="run several controllers, compare with the paper",
                             description="Run controllers in parallel and print Tables 3-6 "
                             "with the paper's values, fault figures and ordering checks.")
    _common(compare, "write all metrics as JSON")
    compare.add_argument("--controllers", default=",".join(CONTROLLERS), metavar="A,B,...",
                         help=f"comma-separated names (default: {','.join(CONTROLLERS)})")
    compare.add_argument("--jobs", type=_positive_int, metavar="N", help=jobs_help)
    compare.add_argument("--out", metavar="DIR", help="also save each run as DIR/<controller>.h5")
    compare.set_defaults(handler=_cmd_compare)

    plot = sub.add_parser("plot", help="draw Figures 6-14 from run records",
                          description="Draw the equivalents of the paper's Figures 6-14 from "
                          "one or more run records (controllers overlaid).")
    plot.add_argument("records", nargs="+", metavar="RECORD", help="run record (.h5)")
    plot.add_argument("--out", required=True, metavar="DIR", help="directory for the figures")
    plot.add_argument("--formats", default="png,pdf", metavar="F,...",
                      help=f"comma-separated, of {','.join(PLOT_FORMATS)} (default: png,pdf)")
    plot.add_argument("--controllers", metavar="A,B,...",
                      help="show only these controllers' runs, in every figure (default: all "
                      "runs in Figures 6, 7 and 14, the proposed controller's in Figures 8-13)")
    plot.set_defaults(handler=_cmd_plot)

    figures = sub.add_parser("figures", help="run the controllers and draw Figures 6-14",
                             description="Run the controllers on CONFIG (records in a temporary "
                             "directory) and draw Figures 6-14, e.g. "
                             "hydftc figures configs/paper_fig.toml --out docs/figures")
    figures.add_argument("config", metavar="CONFIG", help="scenario TOML file")
    figures.add_argument("--out", required=True, metavar="DIR", help="directory for the figures")
    figures.add_argument("--controllers", metavar="A,B,...",
                         help=f"controllers to run and show in every figure (default: "
                         f"{','.join(CONTROLLERS)}, the proposed one alone in Figures 8-13)")
    figures.add_argument("--formats", default="png", metavar="F,...",
                         help=f"comma-separated, of {','.join(PLOT_FORMATS)} (default: png)")
    figures.add_argument("--jobs", type=_positive_int, metavar="N", help=jobs_help)
    figures.add_argument("--backend", choices=BACKENDS, default="compiled",
                         help="closed-loop implementation (default: compiled)")
    figures.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                         help="override a config value; VALUE is TOML (repeatable)")
    _quiet(figures)
    figures.set_defaults(handler=_cmd_figures)

    repro = sub.add_parser("reproduce", help="write docs/reproduction.md",
                           description="Run the paper's comparison and write the generated "
                           "reproduction document.")
    _common(repro, "also write all metrics as JSON")
    repro.add_argument("--out", default=DEFAULT_OUT, metavar="PATH",
                       help=f"Markdown file to write (default: {DEFAULT_OUT})")
    repro.add_argument("--jobs", type=_positive_int, metavar="N", help=jobs_help)
    repro.add_argument("--sensitivity", metavar="FILE",
                       help="TOML file of [[experiment]] title/set entries run as variants")
    repro.set_defaults(handler=_cmd_reproduce)

    sweep = sub.add_parser("sweep", help="run a study of many scenarios, resumable",
                           description="Expand a study file into runs and run those without a "
                           "result in DIR/runs/, in parallel on local processes or on a Dask "
                           "cluster; rebuild DIR/results.parquet and DIR/results.csv.")
    sweep.add_argument("config", metavar="STUDY", help="study TOML file (configs/sweep_*.toml)")
    sweep.add_argument("--out", metavar="DIR", help="sweep directory (required unless --dry-run)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="address of a running Dask scheduler, e.g. tcp://host:8786 "
                       "(default: local processes)")
    sweep.add_argument("--jobs", type=_positive_int, metavar="N",
                       help="local worker processes (default: the CPU count); with --scheduler "
                       "the most runs in flight (default: twice the cluster's threads)")
    sweep.add_argument("--backend", choices=BACKENDS, default="compiled",
                       help="closed-loop implementation (default: compiled)")
    _quiet(sweep)
    sweep.add_argument("--dry-run", action="store_true",
                       help="list the runs (id and swept values) and run nothing")
    sweep.set_defaults(handler=_cmd_sweep)

    report = sub.add_parser("report", help="summary figures and README of a sweep",
                            description="Draw the summary figures of a sweep directory and "
                            "write them with a Markdown summary (README.md).")
    report.add_argument("dir", metavar="DIR", help="sweep directory (hydftc sweep --out DIR)")
    report.add_argument("--out", metavar="DIR", help="report directory (default: DIR/report)")
    report.add_argument("--rmse-limit", type=_positive_float, default=None, metavar="DEG",
                        help="faulty-window RMSE above which a run counts as failed "
                        "(default: 0.5 deg)")
    report.set_defaults(handler=_cmd_report)

    cache = sub.add_parser("cache", help="show or clear the generated-kernel cache",
                           description="Show where the per-robot generated kernels are cached "
                           "(the kernels folder of $HYDFTC_CACHE_DIR, else of $XDG_CACHE_HOME/"
                           "hydftc, else of ~/.cache/hydftc) and how many there are, or delete "
                           "them (a later run regenerates what it needs).")
    cache.add_argument("--clear", action="store_true", help="delete the cached kernels")
    cache.set_defaults(handler=_cmd_cache)
    _add_replay(sub, command)
    add_calibrate_command(sub)
    add_convergence_command(sub)
    add_isolability_command(sub)
    return parser


def _fail(message: str, code: int) -> int:
    print(f"hydftc: error: {message}", file=sys.stderr)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hydftc`` console script; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser(_command_word(argv)).parse_args(argv)
    except SystemExit as exit_:  # --help, --version, usage errors
        return exit_.code if isinstance(exit_.code, int) else EXIT_USAGE
    args.command_line = "hydftc " + shlex.join(argv)
    try:
        return args.handler(args)
    except SimulationError as err:
        return _fail(str(err), EXIT_FAILURE)
    except HydftcError as err:
        return _fail(str(err), EXIT_USAGE)
    except BrokenPipeError:
        return _closed_pipe()
    except OSError as err:
        return _fail(f"{err.filename or ''}: {err.strerror or err}", EXIT_FAILURE)
    except KeyboardInterrupt:
        return _fail("interrupted", EXIT_INTERRUPTED)


def _closed_pipe() -> int:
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
        code = _closed_pipe()
    raise SystemExit(code)


if __name__ == "__main__":
    entry_point()
