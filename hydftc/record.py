"""Run records: one self-describing HDF5 file per run, written atomically, loaded back exactly.

Why HDF5 (through h5py): it is the field's usual container for simulation and experiment
time series; arrays are stored chunked and compressed (gzip with the shuffle filter: lossless,
so a record loads back bit for bit); metadata lives in attributes next to the data it
describes; and the files are read natively by MATLAB (``h5read``), Julia (HDF5.jl), C/C++ and
Python without hydftc installed.

Layout (format ``hydftc-run``, version `FORMAT_VERSION`)::

    /                      attributes:
        format             "hydftc-run"
        format_version     1
        controller         registered controller name
        backend            "compiled" | "python"
        wall_time          wall-clock time of the simulation [s]
        noise_seed         config["noise"]["seed"]
        config             the resolved configuration (JSON)
        metrics            run_metrics(...).to_dict() (JSON), "null" if the config's windows
                           hold no sample (then ``metrics_error`` says why)
        joint_names        JSON list, q order
        actuator_names     JSON list, column order of the actuator signals
        versions           JSON {"hydftc", "pinocchio", "numpy", "numba", "h5py", "python"}
        created            ISO 8601 UTC time of writing
    /record/               one row per record period (config simulation.record_period)
        time (R,) [s], position (R, n) [rad], desired [rad], velocity [rad/s],
        pressure_cap [Pa], pressure_rod [Pa], command [V], mismatched_estimate [rad/s^2],
        mismatched_true [rad/s^2], matched_estimate [N/s], matched_true [N/s],
        leakage_estimate [m^3/(s sqrt(Pa))], leakage_true [m^3/(s sqrt(Pa))], switch [-]
    /full_rate/            one row per controller sample (what the metrics use)
        time (N,) [s], error (N, n) [rad]

Every dataset has the attributes ``unit``, ``symbol`` (the paper's name, also the
`LoadedRun.to_pandas` column stem) and ``description``. Dataset names are the `Trace` field
names (``full_rate/time`` is ``error_time``).
"""

from __future__ import annotations

import datetime
import json
import platform
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import h5py
import numpy as np

from hydftc.atomic import atomic_target
from hydftc.errors import ConfigError, RecordError
from hydftc.simulation.trace import Trace

if TYPE_CHECKING:
    import pandas as pd

    from hydftc.simulation.runner import RunResult

FORMAT_NAME = "hydftc-run"
FORMAT_VERSION = 1
#: gzip level of every dataset (1-9): 4 is within a few % of 9's size at a fraction of its time.
GZIP_LEVEL = 4
#: Rows per chunk along time [-] (about 32-64 kB per chunk for n = 2..4).
CHUNK_ROWS = 4096


class Field(NamedTuple):
    """One `Trace` array in a record.

    Attributes:
        name: `Trace` field name.
        path: Dataset path in the file.
        symbol: The paper's symbol; `to_pandas` column stem.
        unit: SI unit.
        description: What the signal is.
    """

    name: str
    path: str
    symbol: str
    unit: str
    description: str


#: Every Trace array, in Trace order.
FIELDS = (
    Field("time", "record/time", "t", "s", "record time"),
    Field("position", "record/position", "q", "rad", "joint position"),
    Field("desired", "record/desired", "q_d", "rad", "desired joint position"),
    Field("velocity", "record/velocity", "v", "rad/s", "joint velocity"),
    Field("pressure_cap", "record/pressure_cap", "P1", "Pa", "chamber-1 (cap side) pressure"),
    Field("pressure_rod", "record/pressure_rod", "P2", "Pa", "chamber-2 (rod side) pressure"),
    Field("command", "record/command", "u", "V", "saturated valve voltage"),
    Field("mismatched_estimate", "record/mismatched_estimate", "x4_hat", "rad/s^2",
          "mismatched lumped disturbance estimate (NaN if the controller has none)"),
    Field("mismatched_true", "record/mismatched_true", "x4", "rad/s^2",
          "mismatched lumped disturbance, true (nominal model)"),
    Field("matched_estimate", "record/matched_estimate", "x5_hat", "N/s",
          "matched lumped disturbance estimate (NaN if the controller has none)"),
    Field("matched_true", "record/matched_true", "x5", "N/s",
          "matched lumped disturbance, true (nominal model)"),
    Field("leakage_estimate", "record/leakage_estimate", "C_t_hat", "m^3/(s sqrt(Pa))",
          "identified internal leakage coefficient"),
    Field("leakage_true", "record/leakage_true", "C_t", "m^3/(s sqrt(Pa))",
          "true internal leakage coefficient"),
    Field("switch", "record/switch", "s", "-", "fault detection switch (0/1)"),
    Field("fault_value", "record/fault_value", "fault", "channel unit",
          "true value of each faults[k] (columns in config order; hydftc.faults.channels)"),
    Field("error_time", "full_rate/time", "t", "s", "controller sample time"),
    Field("error", "full_rate/error", "e", "rad", "tracking error q - q_d"),
)
#: Fields with one row per record period, except time (the `to_pandas` columns).
SIGNALS = FIELDS[1:14]
_ROOT_ATTRS = ("format", "format_version", "controller", "backend", "wall_time", "noise_seed",
               "config", "metrics", "joint_names", "actuator_names", "versions")


@dataclass(frozen=True)
class LoadedRun:
    """A run record read back from disk.

    Attributes:
        path: The file it was read from.
        controller: Registered controller name.
        config: The resolved configuration of the run.
        trace: The recorded signals, bit for bit as simulated.
        metrics: `RunMetrics.to_dict()` computed when saved (None if the windows held no sample).
        backend: "compiled" or "python".
        wall_time: Wall-clock time of the simulation [s].
        joint_names: Joint names in q order.
        actuator_names: Actuator names in column order.
        versions: Package versions that produced the record.
        format_version: Record format version.
    """

    path: Path
    controller: str
    config: dict
    trace: Trace
    metrics: dict | None
    backend: str
    wall_time: float
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    versions: dict = field(default_factory=dict)
    format_version: int = FORMAT_VERSION

    @property
    def n(self) -> int:
        """Number of joints (= actuators)."""
        return self.trace.position.shape[1]

    @property
    def units(self) -> dict[str, str]:
        """`to_pandas` column -> unit."""
        return {f"{f.symbol}_{j + 1}": f.unit for f in SIGNALS for j in range(self.n)}

    def to_pandas(self) -> pd.DataFrame:
        """The record-rate signals as a DataFrame.

        Index ``time`` [s]; one column per signal and joint/actuator (1-based), signal by
        signal in `Trace` order: ``q_1 .. q_n, q_d_1 .., v_, P1_, P2_, u_, x4_hat_, x4_,
        x5_hat_, x5_, C_t_hat_, C_t_, s_``. Units (SI, as recorded: rad, rad/s, Pa, V,
        rad/s^2, N/s, m^3/(s sqrt(Pa)), -) are in ``df.attrs["units"]``. The full-rate error
        is not included (another rate): it is ``trace.error`` at ``trace.error_time``.
        """
        import pandas as pd

        columns = {f"{f.symbol}_{j + 1}": getattr(self.trace, f.name)[:, j]
                   for f in SIGNALS for j in range(self.n)}
        frame = pd.DataFrame(columns, index=pd.Index(self.trace.time, name="time"))
        frame.attrs["units"] = self.units
        frame.attrs["controller"] = self.controller
        return frame


# --------------------------------------------------------------------------- writing
def versions() -> dict[str, str]:
    """Versions of the packages that determine a run's numbers."""
    import numba
    import pinocchio

    import hydftc

    return {"hydftc": hydftc.__version__, "pinocchio": pinocchio.__version__,
            "numpy": np.__version__, "numba": numba.__version__, "h5py": h5py.__version__,
            "python": platform.python_version()}


def _metrics_json(
    result: RunResult, actuator_names: tuple[str, ...], metrics: Mapping[str, Any] | None
) -> tuple[str, str | None]:
    if metrics is None:
        # Lazy: metrics sits beside record in the data flow (both read a Trace); importing it
        # only here keeps record importable without it and free of any import cycle.
        from hydftc.metrics import run_metrics

        try:
            metrics = run_metrics(result.trace, result.config, actuator_names,
                                  result.wall_time, result.real_time_factor).to_dict()
        except ConfigError as err:  # e.g. a short run whose windows hold no sample
            return "null", str(err)
    return json.dumps(metrics), None


def _write_dataset(group: h5py.Group, name: str, data: np.ndarray, spec: Field) -> None:
    chunks = (min(len(data), CHUNK_ROWS),) + data.shape[1:] if len(data) else None
    dataset = group.create_dataset(
        name, data=data, chunks=chunks, compression="gzip" if chunks else None,
        compression_opts=GZIP_LEVEL if chunks else None, shuffle=bool(chunks),
    )
    dataset.attrs["unit"] = spec.unit
    dataset.attrs["symbol"] = spec.symbol
    dataset.attrs["description"] = spec.description


def _write(handle: h5py.File, result: RunResult, joint_names: tuple[str, ...],
           actuator_names: tuple[str, ...], metrics: Mapping[str, Any] | None) -> None:
    metrics, metrics_error = _metrics_json(result, actuator_names, metrics)
    attrs = handle.attrs
    attrs["format"] = FORMAT_NAME
    attrs["format_version"] = FORMAT_VERSION
    attrs["controller"] = result.controller
    attrs["backend"] = result.backend
    attrs["wall_time"] = float(result.wall_time)
    attrs["noise_seed"] = int(result.config["noise"]["seed"])
    attrs["config"] = json.dumps(result.config)
    attrs["metrics"] = metrics
    if metrics_error is not None:
        attrs["metrics_error"] = metrics_error
    attrs["joint_names"] = json.dumps(list(joint_names))
    attrs["actuator_names"] = json.dumps(list(actuator_names))
    attrs["versions"] = json.dumps(versions())
    attrs["created"] = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    for spec in FIELDS:
        group_name, name = spec.path.split("/")
        group = handle.require_group(group_name)
        _write_dataset(group, name, np.ascontiguousarray(getattr(result.trace, spec.name)), spec)


def _names(result: RunResult, joint_names, actuator_names) -> tuple[tuple, tuple]:
    if joint_names is None or actuator_names is None:
        from hydftc.model.robot import load_robot

        robot = load_robot(result.config["robot"]["urdf"])
        joint_names = joint_names or robot.joint_names
        actuator_names = actuator_names or tuple(a.name for a in robot.actuators)
    return tuple(joint_names), tuple(actuator_names)


def save_run(
    result: RunResult,
    path: str | Path,
    joint_names: tuple[str, ...] | None = None,
    actuator_names: tuple[str, ...] | None = None,
    metrics: Mapping[str, Any] | None = None,
) -> Path:
    """Write `result` as a record at `path`, atomically.

    The file is written to a temporary file in the same directory, flushed and fsynced, then
    moved over `path` with `os.replace`: a failure at any point leaves no partial file and an
    existing file at `path` untouched.

    Args:
        result: A finished run.
        path: Target file (``.h5``); its directory is created if needed.
        joint_names: Joint names in q order; read from the config's robot if None.
        actuator_names: Actuator names in column order; read from the config's robot if None.
        metrics: ``run_metrics(...).to_dict()`` if already computed; else computed here from
            the full-rate error (stored as null if the config's windows hold no sample).

    Returns:
        The path written.
    """
    path = Path(path)
    joint_names, actuator_names = _names(result, joint_names, actuator_names)
    with atomic_target(path) as tmp, h5py.File(tmp, "w") as handle:
        _write(handle, result, joint_names, actuator_names, metrics)
    return path


# --------------------------------------------------------------------------- reading
def _attr(handle: h5py.File, path: Path, name: str) -> Any:
    value = handle.attrs[name]
    return value.decode() if isinstance(value, bytes) else value


def _json_attr(handle: h5py.File, path: Path, name: str) -> Any:
    try:
        return json.loads(_attr(handle, path, name))
    except (TypeError, ValueError) as err:
        raise RecordError(f"{path}: attribute {name!r} is not valid JSON ({err})") from None


def _check_format(handle: h5py.File, path: Path) -> None:
    found = handle.attrs.get("format")
    found = found.decode() if isinstance(found, bytes) else found
    if found != FORMAT_NAME:
        content = ", ".join(sorted(handle.keys())) or "nothing"
        raise RecordError(
            f"{path}: not a hydftc run record (attribute 'format' is {found!r}, expected "
            f"{FORMAT_NAME!r}; the file holds {content})"
        )
    version = int(handle.attrs.get("format_version", -1))
    if not 1 <= version <= FORMAT_VERSION:
        raise RecordError(f"{path}: record format version {version} is not supported "
                          f"(this hydftc reads 1..{FORMAT_VERSION})")
    missing = [a for a in _ROOT_ATTRS if a not in handle.attrs]
    missing += [f.path for f in FIELDS if f.path not in handle]
    if missing:
        raise RecordError(f"{path}: incomplete hydftc run record; missing {', '.join(missing)}")


def _read_trace(handle: h5py.File, path: Path) -> Trace:
    arrays = {f.name: handle[f.path][()] for f in FIELDS}
    rows, samples = arrays["time"].shape, arrays["error_time"].shape
    n = arrays["position"].shape[1] if arrays["position"].ndim == 2 else -1
    for f in FIELDS:
        faults = arrays["fault_value"].shape[1] if arrays["fault_value"].ndim == 2 else -1
        expected = {"time": rows, "error_time": samples, "error": (*samples, n),
                    "fault_value": (*rows, faults)}.get(f.name, (*rows, n))
        if arrays[f.name].shape != expected:
            raise RecordError(f"{path}: dataset {f.path} has shape {arrays[f.name].shape}, "
                              f"expected {expected}")
    return Trace(**arrays)


def load_run(path: str | Path) -> LoadedRun:
    """Read a record written by `save_run` / `RunResult.save`.

    Raises:
        RecordError: If the file is missing, not HDF5, damaged or truncated, or not a hydftc
            run record; the message names the file and what is wrong.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordError(f"{path}: no such record file")
    try:
        with h5py.File(path, "r") as handle:
            _check_format(handle, path)
            trace = _read_trace(handle, path)
            return LoadedRun(
                path=path,
                controller=str(_attr(handle, path, "controller")),
                config=_json_attr(handle, path, "config"),
                trace=trace,
                metrics=_json_attr(handle, path, "metrics"),
                backend=str(_attr(handle, path, "backend")),
                wall_time=float(handle.attrs["wall_time"]),
                joint_names=tuple(_json_attr(handle, path, "joint_names")),
                actuator_names=tuple(_json_attr(handle, path, "actuator_names")),
                versions=_json_attr(handle, path, "versions"),
                format_version=int(handle.attrs["format_version"]),
            )
    except RecordError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as err:
        raise RecordError(f"{path}: not a readable HDF5 run record (damaged or truncated? "
                          f"{type(err).__name__}: {err})") from None
