"""Run records: one self-describing HDF5 file per run, written atomically, checked when read.

This module is the file format only: it writes and reads `RecordContents` (plain data) and
knows nothing of the result type built on it (`hydftc.results.run_result.RunResult`, whose ``save``
and
``hydftc.load_run`` call `write_record` / `read_record`), so the two form no import cycle.

Why HDF5 (through h5py): it is the field's usual container for simulation and experiment
time series; arrays are stored chunked and compressed (gzip with the shuffle filter: lossless,
so a record loads back bit for bit); metadata lives in attributes next to the data it
describes; and the files are read natively by MATLAB (``h5read``), Julia (HDF5.jl), C/C++ and
Python without hydftc installed (``h5py.File(path)["record/position"][()]``).

Layout (format ``hydftc-run``, version `FORMAT_VERSION`)::

    /                      attributes:
        format             "hydftc-run"
        format_version     2
        controller         registered controller name
        backend            "compiled" | "python" | "oracle" ("reference" before 0.2.0)
        wall_time          wall-clock time of the simulation [s]
        noise_seed         config["noise"]["seed"]
        config             the resolved configuration (JSON object)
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
        leakage_estimate [m^3/(s sqrt(Pa))], leakage_true [m^3/(s sqrt(Pa))], switch [-],
        fault_value (R, F): the true value of each faults[k], each column in the unit of its
        fault type's value (attribute ``units``: JSON list, one per column, e.g.
        "m^3/(s sqrt(Pa))" for a leakage, "Pa", "V", "rad", "-"; its ``unit`` says so);
        measured_position [rad], measured_pressure_cap [Pa],
        measured_pressure_rod [Pa], measured_supply_pressure [Pa] (NaN without a supply
        sensor) (what the controller saw; optional: older records lack them and read back NaN),
        contact_force (R, 3 k) [N]: the world-frame force (x, y, z) of each ``contact[k]``
        (optional likewise; no column without contact),
        alarm (R, 9): the diagnoser's current alarm, columns
        `hydftc.diagnosers.alarms.ALARM_FIELDS` (codes; NaN: none; optional likewise)
    /full_rate/            one row per controller sample (what the metrics use)
        time (N,) [s], error (N, n) [rad]
    /signals/              (version 2) extra named signals, any number, e.g. a fault's true
        <name> (R, k) or (N, k)   value; attributes unit, description, rate ("record" |
                                  "full_rate", the time axis it shares), columns (JSON list)

Every dataset of ``record`` and ``full_rate`` has the attributes ``unit``, ``symbol`` (the
paper's name) and ``description``, and (version 2) ``columns``: the JSON list of joint or
actuator names of its columns. Dataset names are the `Trace` field names (``full_rate/time`` is
``error_time``).

Versions: 1 had no ``signals`` group and no ``columns`` attributes; `read_record` migrates it
in memory (no extra signal; column names from ``joint_names`` / ``actuator_names``). A version-2
record written before ``record/fault_value`` had its ``units`` attribute is read without them
(`RecordContents.fault_units` None: the units follow from the config's fault types).

`read_record` checks what it reads, so that a damaged but valid HDF5 file is refused with the
dataset or attribute at fault named: the JSON attributes have their types (``config`` an object
with the sections the rest of hydftc reads, name lists of n strings), the time axes are finite
and increasing, and each dataset has the shape the config implies (rows from the duration and
periods, columns from the joint names).
"""

from __future__ import annotations

import datetime
import importlib.metadata
import json
import math
import platform
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from hydftc.core.atomic import atomic_target
from hydftc.core.errors import HydftcError, RecordError
from hydftc.diagnosers.alarms import ALARM_FIELDS, ALARM_SIZE
from hydftc.faults import fault_labels, fault_units
from hydftc.scenario.contact import contact_labels
from hydftc.simulation.runner import loop_settings
from hydftc.simulation.trace import Trace
from hydftc.version import __version__

if TYPE_CHECKING:  # h5py is imported where a record is written or read (a tenth of a second)
    import h5py

FORMAT_NAME = "hydftc-run"
FORMAT_VERSION = 2
#: gzip level of every dataset (1-9): 4 is within a few % of 9's size at a fraction of its time.
GZIP_LEVEL = 4
#: Rows per chunk along time [-] (about 32-64 kB per chunk for n = 2..4).
CHUNK_ROWS = 4096
#: Time axes a named signal can share: the record rows or the controller samples.
RATES = ("record", "full_rate")
SIGNALS_GROUP = "signals"
FAULT_VALUE = "record/fault_value"
#: The ``unit`` attribute of ``record/fault_value``, whose columns each have their own unit.
FAULT_UNITS = "per column (attribute units)"


class Field(NamedTuple):
    """One `Trace` array in a record.

    Attributes:
        name: `Trace` field name.
        path: Dataset path in the file.
        symbol: The paper's symbol; the `to_pandas` column stem.
        unit: SI unit.
        description: What the signal is.
        columns: "joint", "actuator", "fault" (one per ``faults[k]``), "contact" (x, y, z of
            each ``contact[k]``) or "alarm" (the fields of an alarm row): what its columns
            are ("" for a time axis).
    """

    name: str
    path: str
    symbol: str
    unit: str
    description: str
    columns: str = "joint"


#: Every Trace array, in Trace order.
FIELDS = (
    Field("time", "record/time", "t", "s", "record time", ""),
    Field("position", "record/position", "q", "rad", "joint position"),
    Field("desired", "record/desired", "q_d", "rad", "desired joint position"),
    Field("velocity", "record/velocity", "v", "rad/s", "joint velocity"),
    Field("pressure_cap", "record/pressure_cap", "P1", "Pa", "chamber-1 (cap side) pressure",
          "actuator"),
    Field("pressure_rod", "record/pressure_rod", "P2", "Pa", "chamber-2 (rod side) pressure",
          "actuator"),
    Field("command", "record/command", "u", "V", "saturated valve voltage", "actuator"),
    Field("mismatched_estimate", "record/mismatched_estimate", "x4_hat", "rad/s^2",
          "mismatched lumped disturbance estimate (NaN if the controller has none)"),
    Field("mismatched_true", "record/mismatched_true", "x4", "rad/s^2",
          "mismatched lumped disturbance, true (nominal model)"),
    Field("matched_estimate", "record/matched_estimate", "x5_hat", "N/s",
          "matched lumped disturbance estimate (NaN if the controller has none)", "actuator"),
    Field("matched_true", "record/matched_true", "x5", "N/s",
          "matched lumped disturbance, true (nominal model)", "actuator"),
    Field("leakage_estimate", "record/leakage_estimate", "C_t_hat", "m^3/(s sqrt(Pa))",
          "identified internal leakage coefficient", "actuator"),
    Field("leakage_true", "record/leakage_true", "C_t", "m^3/(s sqrt(Pa))",
          "true internal leakage coefficient", "actuator"),
    Field("switch", "record/switch", "s", "-", "fault detection switch (0/1)", "actuator"),
    Field("fault_value", FAULT_VALUE, "fault", FAULT_UNITS,
          "true value of each faults[k] on its first channel (hydftc.faults.channels)", "fault"),
    Field("measured_position", "record/measured_position", "q_meas", "rad",
          "joint position as measured (noise and sensor faults)"),
    Field("measured_pressure_cap", "record/measured_pressure_cap", "P1_meas", "Pa",
          "chamber-1 pressure as measured", "actuator"),
    Field("measured_pressure_rod", "record/measured_pressure_rod", "P2_meas", "Pa",
          "chamber-2 pressure as measured", "actuator"),
    Field("measured_supply_pressure", "record/measured_supply_pressure", "Ps_meas", "Pa",
          "supply pressure at the valve's port as measured (NaN: no supply sensor)",
          "actuator"),
    Field("contact_force", "record/contact_force", "F_c", "N",
          "world-frame contact force (x, y, z) of each [[contact]], true plant", "contact"),
    Field("alarm", "record/alarm", "alarm", "per column (hydftc.diagnosers.alarms)",
          "the diagnoser's current alarm: time [s], codes, magnitude, explained fractions",
          "alarm"),
    Field("error_time", "full_rate/time", "t", "s", "controller sample time", ""),
    Field("error", "full_rate/error", "e", "rad", "tracking error q - q_d"),
)
#: Fields with one row per record period, except time (the record-rate signals).
SIGNALS = tuple(f for f in FIELDS[1:] if f.path.startswith("record/"))
#: Datasets a record written before they existed lacks (read back as NaN).
OPTIONAL_PATHS = frozenset(f.path for f in FIELDS
                           if f.name.startswith("measured_")
                           or f.name in ("contact_force", "alarm"))
_ROOT_ATTRS = ("format", "format_version", "controller", "backend", "wall_time", "noise_seed",
               "config", "metrics", "joint_names", "actuator_names", "versions")


class Signal(NamedTuple):
    """An extra named per-sample signal of a run (the ``signals`` group).

    Attributes:
        values: One row per sample of its rate, one column per name: (R, k) or (N, k).
        unit: SI unit.
        description: What it is.
        rate: "record" (rows of ``record/time``) or "full_rate" (of ``full_rate/time``).
        columns: A name per column, e.g. actuator names.
    """

    values: np.ndarray
    unit: str
    description: str
    rate: str
    columns: tuple[str, ...]


class RecordContents(NamedTuple):
    """Everything a record file holds, as plain data.

    Attributes:
        controller: Registered controller name.
        config: The resolved configuration of the run.
        trace: The recorded signals.
        wall_time: Wall-clock time of the simulation [s].
        backend: "compiled", "python" or "oracle" ("reference" before 0.2.0).
        joint_names: Joint names in q order.
        actuator_names: Actuator names in column order.
        versions: Package versions that produced the run.
        metrics: ``RunMetrics.to_dict()`` (None if the config's windows held no sample).
        metrics_error: Why metrics is None (else None).
        signals: Extra named signals, name -> `Signal`.
        format_version: Version of the file it was read from (`FORMAT_VERSION` when writing).
        fault_units: The unit of each ``faults[k]`` value column (None: from the config's
            fault types, `hydftc.faults.fault_units`; so is a record that predates them read).
    """

    controller: str
    config: dict
    trace: Trace
    wall_time: float
    backend: str
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    versions: dict
    metrics: dict | None
    metrics_error: str | None = None
    signals: Mapping[str, Signal] = {}
    format_version: int = FORMAT_VERSION
    fault_units: tuple[str, ...] | None = None


# --------------------------------------------------------------------------- writing
def versions() -> dict[str, str]:
    """Versions of the packages that determine a run's numbers.

    h5py's is its installed distribution's (what ``h5py.__version__`` gives), read without
    importing it: every run records its versions, and most runs write no record.
    """
    import numba
    import pinocchio

    return {"hydftc": __version__, "pinocchio": pinocchio.__version__,
            "numpy": np.__version__, "numba": numba.__version__,
            "h5py": importlib.metadata.version("h5py"), "python": platform.python_version()}


def _write_dataset(group: h5py.Group, name: str, data: np.ndarray,
                   attrs: Mapping[str, str]) -> None:
    # Chunks (and so compression) need every dimension positive: an empty dataset, no rows or
    # no columns (a run without faults has none in record/fault_value), is stored contiguous.
    chunks = (min(len(data), CHUNK_ROWS),) + data.shape[1:] if data.size else None
    dataset = group.create_dataset(
        name, data=data, chunks=chunks, compression="gzip" if chunks else None,
        compression_opts=GZIP_LEVEL if chunks else None, shuffle=bool(chunks),
    )
    for key, value in attrs.items():
        dataset.attrs[key] = value


def _column_names(spec: Field, contents: RecordContents) -> list[str]:
    if spec.columns == "joint":
        return list(contents.joint_names)
    if spec.columns == "fault":
        return fault_labels(contents.config.get("faults", []))
    if spec.columns == "contact":
        return contact_labels(contents.config.get("contact", []))
    if spec.columns == "alarm":
        return list(ALARM_FIELDS)
    return list(contents.actuator_names) if spec.columns == "actuator" else []


def _write(handle: h5py.File, contents: RecordContents) -> None:
    attrs = handle.attrs
    attrs["format"] = FORMAT_NAME
    attrs["format_version"] = FORMAT_VERSION
    attrs["controller"] = contents.controller
    attrs["backend"] = contents.backend
    attrs["wall_time"] = float(contents.wall_time)
    attrs["noise_seed"] = int(contents.config["noise"]["seed"])
    attrs["config"] = json.dumps(contents.config)
    attrs["metrics"] = json.dumps(contents.metrics)
    if contents.metrics_error is not None:
        attrs["metrics_error"] = contents.metrics_error
    attrs["joint_names"] = json.dumps(list(contents.joint_names))
    attrs["actuator_names"] = json.dumps(list(contents.actuator_names))
    attrs["versions"] = json.dumps(contents.versions)
    attrs["created"] = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    units = (fault_units(contents.config.get("faults", [])) if contents.fault_units is None
             else list(contents.fault_units))
    for spec in FIELDS:
        group_name, name = spec.path.split("/")
        described = {"unit": spec.unit, "symbol": spec.symbol, "description": spec.description,
                     "columns": json.dumps(_column_names(spec, contents))}
        if spec.columns == "fault":
            described["units"] = json.dumps(units)
        _write_dataset(handle.require_group(group_name), name,
                       np.ascontiguousarray(getattr(contents.trace, spec.name)), described)
    group = handle.require_group(SIGNALS_GROUP)
    for name, signal in contents.signals.items():
        _write_dataset(group, name, np.ascontiguousarray(signal.values, dtype=float),
                       {"unit": signal.unit, "description": signal.description,
                        "rate": signal.rate, "columns": json.dumps(list(signal.columns))})


def write_record(path: str | Path, contents: RecordContents) -> Path:
    """Write `contents` as a record at `path`, atomically.

    The file is written to a temporary file in the same directory, flushed and fsynced, then
    moved over `path` with `os.replace`: a failure at any point leaves no partial file and an
    existing file at `path` untouched.

    Returns:
        The path written.
    """
    import h5py

    path = Path(path)
    with atomic_target(path) as tmp, h5py.File(tmp, "w") as handle:
        _write(handle, contents)
    return path


# --------------------------------------------------------------------------- reading
def _attr(handle: h5py.File, name: str) -> Any:
    value = handle.attrs[name]
    return value.decode() if isinstance(value, bytes) else value


def _json_attr(handle: h5py.File, path: Path, name: str, kind: type | tuple[type, ...],
               what: str) -> Any:
    try:
        value = json.loads(_attr(handle, name))
    except (TypeError, ValueError) as err:
        raise RecordError(f"{path}: attribute {name!r} is not valid JSON ({err})") from None
    if not isinstance(value, kind):
        raise RecordError(f"{path}: attribute {name!r} is a JSON {type(value).__name__}, "
                          f"expected {what}")
    return value


def _names(handle: h5py.File, path: Path, name: str) -> tuple[str, ...]:
    names = _json_attr(handle, path, name, list, "a list of names")
    if not all(isinstance(n, str) and n for n in names):
        raise RecordError(f"{path}: attribute {name!r} = {names!r} must list non-empty strings")
    return tuple(names)


def _check_format(handle: h5py.File, path: Path) -> int:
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
    missing += [f.path for f in FIELDS if f.path not in handle
                and not (version == 1 and f.columns == "fault") and f.path not in OPTIONAL_PATHS]
    if missing:
        raise RecordError(f"{path}: incomplete hydftc run record; missing {', '.join(missing)}")
    return version


def _check_config(config: dict, path: Path) -> tuple[int, int]:
    """(record rows, controller samples) the config implies; RecordError if it cannot say."""
    try:
        settings = loop_settings(config)
        urdf = config["robot"]["urdf"]
        faults = config.get("faults", [])
        onsets = [float(f["onset"]) for f in faults]
    except HydftcError as err:
        raise RecordError(f"{path}: attribute 'config' is inconsistent ({err})") from None
    except (KeyError, TypeError, ValueError, AttributeError) as err:
        raise RecordError(f"{path}: attribute 'config' is not a hydftc configuration (lacks "
                          f"or mistypes {err}); expected the resolved config of the run") from None
    if not isinstance(urdf, str) or not all(math.isfinite(t) for t in onsets):
        raise RecordError(f"{path}: attribute 'config' has robot.urdf = {urdf!r} and fault "
                          f"onsets {onsets}; expected a path string and finite times [s]")
    records = (settings.samples - 1) // settings.record_every + 1
    return records, settings.samples


def _check_time(values: np.ndarray, path: Path, dataset: str) -> None:
    if not np.isfinite(values).all():
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise RecordError(f"{path}: dataset {dataset} has a non-finite time "
                          f"({values[bad]} at row {bad}); expected finite times [s]")
    if values.size > 1 and not (np.diff(values) > 0).all():
        bad = int(np.flatnonzero(np.diff(values) <= 0)[0]) + 1
        raise RecordError(f"{path}: dataset {dataset} is not increasing at row {bad} "
                          f"({values[bad - 1]} then {values[bad]} s)")


def _read_trace(
    handle: h5py.File, path: Path, rows: int, samples: int, n: int, faults: int, valves: int,
    contacts: int = 0,
) -> Trace:
    """The Trace datasets, each checked against the shape the config and names imply."""
    import h5py

    arrays = {}
    widths = {"fault": faults, "actuator": valves, "contact": 3 * contacts,
              "alarm": ALARM_SIZE}
    for f in FIELDS:
        count = samples if f.path.startswith("full_rate/") else rows
        width = widths.get(f.columns, n)
        expected = (count,) if not f.columns else (count, width)
        if f.path not in handle:  # a version-1 record: no fault values were recorded
            arrays[f.name] = np.full(expected, np.nan)
            continue
        dataset = handle[f.path]
        if not isinstance(dataset, h5py.Dataset) or dataset.shape != expected:
            found = getattr(dataset, "shape", "a group")
            raise RecordError(f"{path}: dataset {f.path} has shape {found}, expected "
                              f"{expected} (from the config's duration, periods and faults, "
                              f"the {n} joint and {valves} actuator names)")
        arrays[f.name] = np.asarray(dataset[()], dtype=float)
    _check_time(arrays["time"], path, "record/time")
    _check_time(arrays["error_time"], path, "full_rate/time")
    return Trace(**arrays)


def _read_fault_units(handle: h5py.File, path: Path, faults: int) -> tuple[str, ...] | None:
    """The ``units`` of ``record/fault_value`` (None if the record predates them)."""
    dataset = handle.get(FAULT_VALUE)
    raw = None if dataset is None else dataset.attrs.get("units")
    if raw is None:
        return None
    where = f"attribute 'units' of {FAULT_VALUE}"
    try:
        units = json.loads(raw.decode() if isinstance(raw, bytes) else raw)
    except (TypeError, ValueError) as err:
        raise RecordError(f"{path}: {where} is not valid JSON ({err})") from None
    if not (isinstance(units, list) and len(units) == faults
            and all(isinstance(u, str) for u in units)):
        raise RecordError(f"{path}: {where} = {units!r}; expected a list of {faults} unit "
                          "strings, one per faults[k]")
    return tuple(units)


def _read_signals(handle: h5py.File, path: Path, rows: int, samples: int) -> dict[str, Signal]:
    group = handle.get(SIGNALS_GROUP)
    signals = {}
    for name, dataset in (group or {}).items():
        where = f"{SIGNALS_GROUP}/{name}"
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in dataset.attrs.items()}
        rate = attrs.get("rate")
        if rate not in RATES:
            raise RecordError(f"{path}: dataset {where} has rate {rate!r}; expected one of "
                              f"{', '.join(RATES)}")
        try:
            columns = tuple(json.loads(attrs.get("columns", "[]")))
        except (TypeError, ValueError):
            columns = ()
        expected = (rows if rate == "record" else samples, len(columns))
        if dataset.shape != expected:
            raise RecordError(f"{path}: dataset {where} has shape {dataset.shape}, expected "
                              f"{expected} (rate {rate}, columns {list(columns)})")
        signals[name] = Signal(np.asarray(dataset[()], dtype=float), str(attrs.get("unit", "")),
                               str(attrs.get("description", "")), rate, columns)
    return signals


def _contents(handle: h5py.File, path: Path) -> RecordContents:
    version = _check_format(handle, path)
    config = _json_attr(handle, path, "config", dict, "an object (the run's configuration)")
    joints, actuators = _names(handle, path, "joint_names"), _names(handle, path, "actuator_names")
    if len(actuators) < len(joints):
        raise RecordError(f"{path}: attribute 'actuator_names' lists {len(actuators)} names for "
                          f"{len(joints)} joints {list(joints)}; expected one per valve, at "
                          "least one per joint")
    rows, samples = _check_config(config, path)
    trace = _read_trace(handle, path, rows, samples, len(joints), len(config.get("faults", [])),
                        len(actuators), len(config.get("contact", [])))
    metrics_error = handle.attrs.get("metrics_error")
    return RecordContents(
        controller=str(_attr(handle, "controller")),
        config=config,
        trace=trace,
        wall_time=float(handle.attrs["wall_time"]),
        backend=str(_attr(handle, "backend")),
        joint_names=joints,
        actuator_names=actuators,
        versions=_json_attr(handle, path, "versions", dict, "an object"),
        metrics=_json_attr(handle, path, "metrics", (dict, type(None)), "an object or null"),
        metrics_error=None if metrics_error is None else str(metrics_error),
        # Version 1 had no signals group: migrated as a run with no extra signal.
        signals=_read_signals(handle, path, rows, samples) if version >= 2 else {},
        format_version=version,
        fault_units=_read_fault_units(handle, path, len(config.get("faults", []))),
    )


def read_record(path: str | Path) -> RecordContents:
    """Read and check a record written by `write_record` (any supported format version).

    Raises:
        RecordError: If the file is missing, not HDF5, damaged or truncated, not a hydftc
            run record, or holds inconsistent data; the message names the file and the
            attribute or dataset at fault.
    """
    import h5py

    path = Path(path)
    if not path.is_file():
        raise RecordError(f"{path}: no such record file")
    try:
        with h5py.File(path, "r") as handle:
            return _contents(handle, path)
    except RecordError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as err:
        raise RecordError(f"{path}: not a readable HDF5 run record (damaged or truncated? "
                          f"{type(err).__name__}: {err})") from None
