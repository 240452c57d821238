"""One result type for a run, just simulated or loaded from disk: `RunResult`.

`hydftc.simulate` returns one, `hydftc.load_run` reads one back (bit for bit), and both have
the same names, units, config, versions, ``.metrics``, ``.to_pandas()``, ``.plot(kind)`` (the
figure code of ``hydftc plot``) and ``.save(path)``.

Where it sits: above the closed loop (`hydftc.simulation`, whose `SimulationOutput` it wraps),
the record format (`hydftc.results.record`), the metrics and the figures
(`hydftc.visualisation.plots`), all of which
it uses and none of which import it; the replay, sweeps and the CLI build on it. So there is no
import cycle: `hydftc.results.record` reads and writes plain `RecordContents` and knows nothing of
this
type, and `hydftc.visualisation.plots` draws anything with a trace, names and a config.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import hydftc.compiler.progress as _progress
from hydftc.analysis.metrics import RunMetrics, run_metrics
from hydftc.controllers.registry import ControllerRegistry
from hydftc.controllers.registry import registry as default_registry
from hydftc.core.deprecation import renamed_attributes
from hydftc.core.errors import ConfigError, RecordError
from hydftc.diagnosers.alarms import ALARM_FIELDS
from hydftc.faults import fault_labels, fault_units
from hydftc.results.record import (
    FIELDS,
    FORMAT_VERSION,
    SIGNALS,
    RecordContents,
    Signal,
    read_record,
    versions,
    write_record,
)
from hydftc.scenario.contact import contact_labels
from hydftc.simulation.runner import SimulationOutput, prepare, run_closed_loop
from hydftc.simulation.setup import Scenario
from hydftc.simulation.trace import Trace

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

#: `to_pandas` rates: one row per record period, or per controller sample.
RATES = ("record", "full")
_ERROR = FIELDS[-1]


def column_name(symbol: str, name: str, unit: str) -> str:
    """A `to_pandas` column: quantity, joint or actuator name, unit, e.g. ``q[hip] [rad]``."""
    return f"{symbol}[{name}] [{unit}]"


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class RunResult:
    """One run of one controller on one scenario, simulated or loaded.

    Attributes:
        controller: Registered controller name.
        config: The resolved configuration of the run (re-runnable as is).
        trace: The recorded signals (`Trace`; SI units, see `hydftc.results.record.FIELDS`).
        wall_time: Wall-clock time of the simulation [s].
        backend: "compiled", "python" or "oracle" ("reference" in records of before 0.2.0).
        joint_names: Joint names in q order (the trace's joint columns).
        actuator_names: Actuator names (the trace's actuator columns).
        versions: Package versions that produced the run.
        signals: Extra named per-sample signals (name -> `hydftc.results.record.Signal`).
        path: The record file it was loaded from or saved to last (None if never on disk).
        format_version: Record format version it was read from (the current one if simulated).
        stored_metrics: The metrics as saved in its record (None if simulated, or if the
            record's windows held no sample).
        end_stops: Contacts with the stroke ends found in the run (simulated runs only; a
            record keeps the positions they can be found from again).
        plant_steps: (accepted, rejected) plant integration steps [-] (simulated runs only;
            None for a loaded record).
        stored_fault_units: The units of the fault columns as saved in its record (None if
            simulated, or if its record predates them: then `fault_units` reads the config).
    """

    controller: str
    config: dict
    trace: Trace
    wall_time: float
    backend: str
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    versions: dict = dataclasses.field(default_factory=dict)
    signals: Mapping[str, Signal] = dataclasses.field(default_factory=dict)
    path: Path | None = None
    format_version: int = FORMAT_VERSION
    stored_metrics: dict | None = None
    end_stops: tuple = ()
    plant_steps: tuple[int, int] | None = None
    stored_fault_units: tuple[str, ...] | None = None

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_output(cls, output: SimulationOutput) -> RunResult:
        """The result of a just-finished simulation."""
        return cls(output.controller, output.config, output.trace, output.wall_time,
                   output.backend, tuple(output.joint_names), tuple(output.actuator_names),
                   versions(), end_stops=tuple(output.end_stops),
                   plant_steps=output.plant_steps)

    @classmethod
    def from_contents(cls, contents: RecordContents, path: Path | None = None) -> RunResult:
        """The result held by a record's contents (see `hydftc.results.record.read_record`)."""
        return cls(contents.controller, contents.config, contents.trace, contents.wall_time,
                   contents.backend, contents.joint_names, contents.actuator_names,
                   contents.versions, dict(contents.signals), path, contents.format_version,
                   contents.metrics, stored_fault_units=contents.fault_units)

    def replace(self, **changes: Any) -> RunResult:
        """A copy with some attributes changed (e.g. ``config=...``); metrics recomputed.

        A new config also drops the stored fault units (its faults may differ): they follow
        from its fault types, unless ``stored_fault_units`` is given too.
        """
        if "config" in changes:
            changes.setdefault("stored_fault_units", None)
        return dataclasses.replace(self, **changes)

    # ----------------------------------------------------------------- properties
    @property
    def n(self) -> int:
        """Number of joints (= actuators)."""
        return self.trace.position.shape[1]

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.config["simulation"]["duration"])

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second [-]."""
        return self.duration / self.wall_time

    @property
    def robot(self) -> str:
        """The robot's name: the stem of its URDF file."""
        return Path(self.config["robot"]["urdf"]).stem

    @functools.cached_property
    def metrics(self) -> RunMetrics:
        """The paper's metrics and fault-tolerance figures of this run (`hydftc.analysis.metrics`).

        Raises:
            ConfigError: If a metrics window of the config holds no controller sample.
        """
        return run_metrics(self.trace, self.config, self.actuator_names, self.wall_time,
                           self.real_time_factor)

    @property
    def fault_units(self) -> tuple[str, ...]:
        """The unit of each ``faults[k]`` value column (`hydftc.faults.FaultType.unit`)."""
        if self.stored_fault_units is not None:
            return self.stored_fault_units
        return tuple(fault_units(self.config.get("faults", [])))

    @property
    def units(self) -> dict[str, str]:
        """Column of `to_pandas` (record rate) -> unit."""
        return {column: unit for column, unit, _ in self._columns()}

    # ----------------------------------------------------------------- views
    def _names_of(self, columns: str) -> tuple[str, ...]:
        if columns == "fault":
            return tuple(fault_labels(self.config.get("faults", [])))
        if columns == "contact":
            return tuple(contact_labels(self.config.get("contact", [])))
        if columns == "alarm":
            return ALARM_FIELDS
        return self.actuator_names if columns == "actuator" else self.joint_names

    def _record_rows(self) -> np.ndarray:
        """Index of each record row's controller sample in the full-rate arrays (R,)."""
        rows = np.searchsorted(self.trace.error_time, self.trace.time)
        rows = np.clip(rows, 0, len(self.trace.error_time) - 1)
        if not np.array_equal(self.trace.error_time[rows], self.trace.time):
            raise RecordError(f"{self.path or self.controller}: record times are not controller "
                              "sample times; cannot align the tracking error")
        return rows

    def _columns(self, rate: str = "record") -> list[tuple[str, str, np.ndarray]]:
        """(column, unit, values) of every column of `to_pandas` at `rate`."""
        if rate not in RATES:
            raise ConfigError(f"to_pandas rate {rate!r} is not one of {', '.join(RATES)}")
        out = []
        specs = SIGNALS + (_ERROR,) if rate == "record" else (_ERROR,)
        rows = self._record_rows() if rate == "record" else slice(None)
        for spec in specs:
            values = getattr(self.trace, spec.name)
            values = values[rows] if spec is _ERROR else values
            names = self._names_of(spec.columns)
            units = self.fault_units if spec.columns == "fault" else (spec.unit,) * len(names)
            for j, (name, unit) in enumerate(zip(names, units, strict=True)):
                out.append((column_name(spec.symbol, name, unit), unit, values[:, j]))
        wanted = "record" if rate == "record" else "full_rate"
        for name, signal in self.signals.items():
            if signal.rate == wanted:
                for j, column in enumerate(signal.columns):
                    out.append((column_name(name, column, signal.unit), signal.unit,
                                signal.values[:, j]))
        return out

    def to_pandas(self, rate: str = "record") -> pd.DataFrame:
        """The signals as a DataFrame, columns named after joints and actuators with units.

        Args:
            rate: "record": index ``time`` [s] at the record rows, every recorded signal and
                the tracking error there, e.g. ``q[hip] [rad]``, ``P1[hip_cylinder] [Pa]``,
                ``e[knee] [rad]``, in `Trace` order; "full": index at every controller sample,
                the tracking error ``e[...] [rad]`` only (what the metrics use).

        Units (SI, as recorded) are also in ``df.attrs["units"]`` (column -> unit).
        """
        import pandas as pd

        columns = self._columns(rate)
        time = self.trace.time if rate == "record" else self.trace.error_time
        frame = pd.DataFrame({c: v for c, _, v in columns}, index=pd.Index(time, name="time"))
        frame.attrs["units"] = {"time": "s", **{c: u for c, u, _ in columns}}
        frame.attrs["controller"] = self.controller
        return frame

    def plot(self, kind: str = "errors") -> Figure:
        """One of the paper's figures of this run, drawn as ``hydftc plot`` draws it.

        Args:
            kind: One of `hydftc.visualisation.plots.figure_kinds` of this run: "tracking",
                "errors",
                "detection", "leakage", "mismatched", "matched", "pressures_<actuator>",
                "control".

        Returns:
            A matplotlib Figure (Agg canvas; Jupyter shows it inline).
        """
        from hydftc.visualisation.plots import figure  # lazy: matplotlib only when plotting

        return figure([self], kind).figure

    def save(self, path: str | Path) -> Path:
        """Write this run as an HDF5 record (layout in `hydftc.results.record`), atomically."""
        write_record(path, self.contents())
        return Path(path)

    def contents(self) -> RecordContents:
        """What its record holds (metrics as stored, else computed; null if they cannot be)."""
        metrics, error = self.stored_metrics, None
        if metrics is None:
            try:
                metrics = self.metrics.to_dict()
            except ConfigError as err:  # e.g. a short run whose windows hold no sample
                error = str(err)
        return RecordContents(self.controller, self.config, self.trace, self.wall_time,
                              self.backend, self.joint_names, self.actuator_names,
                              self.versions, metrics, error, dict(self.signals),
                              fault_units=self.fault_units)

    def __repr__(self) -> str:
        where = f", path='{self.path}'" if self.path is not None else ""
        return (f"RunResult(controller='{self.controller}', robot='{self.robot}', "
                f"duration={self.duration:g} s, joints={list(self.joint_names)}, "
                f"records={len(self.trace.time)}, samples={len(self.trace.error_time)}, "
                f"backend='{self.backend}', wall_time={self.wall_time:.2f} s{where})")


def load_run(path: str | Path) -> RunResult:
    """Read a record written by `RunResult.save` (older format versions are migrated).

    Raises:
        RecordError: If the file is missing, not HDF5, damaged, truncated, inconsistent or not
            a hydftc run record; the message names the file and the dataset or attribute.
    """
    return RunResult.from_contents(read_record(path), Path(path))


def simulate(
    scenario: Scenario,
    controller: str,
    backend: str = "compiled",
    registry: ControllerRegistry = default_registry,
    progress: bool | None = False,
) -> RunResult:
    """Run `controller` on `scenario` and return its `RunResult`.

    Args:
        scenario: Built scenario (see `build_scenario`).
        controller: Registered controller name.
        backend: "compiled", "python" or "oracle" (see `hydftc.simulation.run_closed_loop`).
        registry: Where controller names are looked up.
        progress: Show what happens (for notebooks and scripts): a notice while kernels compile
            on a first run, then a bar of simulated time (a widget in Jupyter). The compiled
            loop runs in one call, so the bar advances when the loop returns. None: only on a
            terminal.

    Raises:
        SimulationError: If the state diverges (quantity, actuator or joint, time).
    """
    show = True if progress is None and _progress.interactive() else progress
    if not show:
        return RunResult.from_output(run_closed_loop(scenario, controller, backend, registry))
    robot = Path(scenario.config["robot"]["urdf"]).stem
    with _progress.compile_notice(robot, True):
        prepare(scenario, controller, backend, registry)
    duration = float(scenario.config["simulation"]["duration"])
    with _progress.bar(duration, f"{controller} on {robot}", True, "s", notebook=True) as shown:
        result = RunResult.from_output(run_closed_loop(scenario, controller, backend, registry))
        shown.update(duration)
        shown.set_postfix_str(f"real-time factor {result.real_time_factor:.3g}")
    return result


def compile_once(
    scenarios: Sequence[Scenario], controllers: Sequence[str], backend: str = "compiled",
    enabled: bool | None = None, registry: ControllerRegistry = default_registry,
) -> None:
    """Compile (or load from cache) what the runs will need, in this process, before workers.

    numba caches the compiled loop and every robot's kernels on disk; done here once, the worker
    processes load them (about a second each) instead of compiling the same kernels side by
    side. Prints the compile notice of `hydftc.compiler.progress.compile_notice` if it takes long.

    Args:
        scenarios: One built scenario per distinct robot (the kernels are per robot).
        controllers: The controllers the runs use (a user's compiled law has its own loop).
        backend: The backend the runs use; nothing is compiled ahead for "python" or
            "oracle" beyond the robot's kernels.
        enabled: Show the notice; None: only on a terminal.
        registry: Where controller names are looked up.
    """
    for scenario in scenarios:
        robot = Path(scenario.config["robot"]["urdf"]).stem
        with _progress.compile_notice(robot, enabled):
            for name in dict.fromkeys(controllers):
                prepare(one_sample(scenario), name, backend, registry)


def one_sample(scenario: Scenario) -> Scenario:
    """`scenario` cut to one controller sample: the same compiled code, with no long trace.

    The loop's types depend on the arrays' kinds and dimensions, not on their lengths, so
    preparing this loads what the full run needs without allocating (and filling) its trace.
    """
    simulation = scenario.config["simulation"]
    config = {**scenario.config, "simulation": {**simulation,
                                                "duration": simulation["controller_period"]}}
    return scenario._replace(config=config)


__getattr__ = renamed_attributes(__name__, {"LoadedRun": f"{__name__}:RunResult"})  # 0.2.0
