"""Per-run result files of a sweep and the table built from them.

Layout of a sweep directory::

    DIR/study.json          the expanded study: name, source file, runs (id, controller, values)
    DIR/runs/<id>.json      one finished run (written atomically as it completes)
    DIR/results.parquet     one row per run (rebuilt from runs/ after every sweep)
    DIR/results.csv         the same table as CSV

A run file holds ``{"id", "index", "controller", "values", "status": "ok" | "failed",
"error", "error_type", "metrics" (`RunMetrics.to_dict`, tracking in degrees) | null,
"wall_time" [s], "config" (resolved) | null, "host", "hydftc_version"}``.

Table columns (`results_table`), one row per run: ``run_id``, ``index``, ``status``, ``error``,
``controller``, one column per swept key (named by the key, e.g. ``faults[0].final``), the scenario
columns ``fault_final_<actuator>`` [m^3/(s sqrt(Pa))] (the magnitude of its internal-leakage fault,
0 without one), ``fault_profile_<actuator>``, ``fault_onset_<actuator>`` [s], the single-fault
summary ``fault_size`` (largest final value), ``fault_actuator`` and ``fault_profile`` ("none" when
no actuator has a fault of non-zero size), ``detection_threshold`` [N/s], ``position_std`` [rad];
the metrics ``<window>_<joint>_<metric>`` [deg] (window healthy | faulty, metric max | mean | std |
rmse), ``detection_status_<a>``, ``detection_time_<a>`` [s], ``detection_delay_<a>`` [s],
``false_alarm_<a>``, ``false_alarms`` (count over actuators), ``identification_relative_<a>``,
``identification_mean_relative_<a>`` [-], ``transient_peak_<a>_<joint>`` [deg], ``transient_peak``
(largest of them) [deg], ``wall_time`` (whole task) [s], ``sim_wall_time`` [s] and
``real_time_factor`` [-]; the first fault of any type: ``fault_type`` ("none"), ``fault_mode``
(sensor faults), ``fault_target``, ``fault_magnitude`` [its type's unit], ``fault_onset`` [s],
``fault_verdict`` and ``fault_alarms`` (`hydftc.analysis.metrics.fault_outcomes`),
``fault_alarm_delay`` [s]
(first alarm after the onset) and ``fault_peak_<joint>`` [deg] (peak |e| in the transient window
after it); ``fault_label``, the fault as a diagnoser names it ("type location (mode)"; "none"
for a healthy run, a fault of size 0 included); per diagnoser of the study
(`hydftc.studies.sweep.diagnosis`), ``diagnosis_<name>_<field>`` for the fields of
`hydftc.analysis.diagnosis.Score` (``diagnosed``, ``correct``, ``detection_delay`` [s],
``isolation_delay`` [s], ``magnitude`` and ``true_magnitude`` [the type's unit],
``false_alarms``, ``final``) and ``diagnosis_<name>_error``.

A fault of size 0 is a healthy actuator in the table: a detection on it is a false alarm
(``false_alarm_<a>``, ``detection_status_<a>`` "false_alarm") and no detection is "quiet",
where `hydftc.analysis.metrics` (the run file) reports "detected" after the onset, or "missed".
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hydftc.analysis.diagnosis import fault_truth
from hydftc.analysis.metrics import METRICS, WINDOWS
from hydftc.faults import fault_types, upgraded_entry
from hydftc.studies.sweep.diagnosis import SCORE_FIELDS

RUNS_DIR = "runs"
STUDY_FILE = "study.json"
TABLE_PARQUET = "results.parquet"
TABLE_CSV = "results.csv"
#: Run statuses of a result file.
STATUS_OK, STATUS_FAILED = "ok", "failed"


def run_file(out: str | Path, run_id: str) -> Path:
    """``out/runs/<run_id>.json``."""
    return Path(out) / RUNS_DIR / f"{run_id}.json"


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write `data` to `path` durably: temporary file, fsync, os.replace, fsync of the directory.

    A reader (or a resumed sweep) sees either no file or the complete file, even after a crash.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    try:
        dir_fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # e.g. a platform without directory handles
        return path
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)
    return path


def write_json_atomic(path: str | Path, document: Mapping[str, Any]) -> Path:
    """`document` as indented JSON, written with `write_bytes_atomic`."""
    return write_bytes_atomic(path, (json.dumps(document, indent=2) + "\n").encode())


def write_run(out: str | Path, record: Mapping[str, Any]) -> Path:
    """Write one run's result file ``out/runs/<id>.json`` atomically."""
    return write_json_atomic(run_file(out, record["id"]), record)


def read_run(path: str | Path) -> dict | None:
    """One result file, or None if it is missing or not a complete run record."""
    try:
        record = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or not {"id", "status"} <= set(record):
        return None
    return record


def finished_ids(out: str | Path) -> set[str]:
    """Ids of the runs under ``out/runs/`` whose result file is complete."""
    runs = Path(out) / RUNS_DIR
    if not runs.is_dir():
        return set()
    return {p.stem for p in runs.glob("*.json") if read_run(p) is not None}


def load_runs(out: str | Path, ids: Sequence[str] | None = None) -> list[dict]:
    """The result records under ``out/runs/``.

    Those of `ids` in that order (missing ones skipped), or all of them by expansion index.
    """
    if ids is not None:
        records = (read_run(run_file(out, i)) for i in ids)
        return [r for r in records if r is not None]
    every = [read_run(p) for p in sorted((Path(out) / RUNS_DIR).glob("*.json"))]
    return sorted((r for r in every if r is not None), key=lambda r: r.get("index", 0))


# --------------------------------------------------------------------------- table
def _number(value: Any) -> float:
    return math.nan if value is None else float(value)


def _actuators(records: Iterable[Mapping[str, Any]]) -> list[str]:
    names: dict[str, None] = {}
    for record in records:
        for name in (record.get("metrics") or {}).get("detection", {}):
            names[name] = None
        for fault in (record.get("config") or {}).get("faults", []):
            if fault.get("actuator"):
                names[fault["actuator"]] = None
    return list(names)


def _fault_columns(config: Mapping[str, Any] | None, metrics: Mapping[str, Any] | None) -> dict:
    """The first fault of the run, any type, and what the detector made of it."""
    faults = [upgraded_entry(f) for f in (config or {}).get("faults", [])]
    outcomes = (metrics or {}).get("fault_outcomes") or [{}]
    if not faults:
        return {"fault_type": "none", "fault_mode": None, "fault_target": None,
                "fault_magnitude": math.nan,
                "fault_onset": math.nan, "fault_verdict": None, "fault_alarms": None,
                "fault_alarm_delay": math.nan}
    first, outcome = faults[0], outcomes[0]
    alarms = outcome.get("alarms") or {}
    delay = min(alarms.values()) - float(first["onset"]) if alarms else math.nan
    return {
        "fault_type": first["type"], "fault_mode": first.get("mode"),
        "fault_target": outcome.get("target"),
        "fault_magnitude": _number(first.get("magnitude")), "fault_onset": float(first["onset"]),
        "fault_verdict": outcome.get("verdict"),
        "fault_alarms": ", ".join(sorted(alarms)) if alarms else "none",
        "fault_alarm_delay": delay,
        **{f"fault_peak_{j}": _number(p) for j, p in (outcome.get("peak") or {}).items()},
    }


def _diagnosis_columns(metrics: Mapping[str, Any] | None) -> dict[str, Any]:
    """The ``diagnosis_<name>_<field>`` columns of each diagnoser the run was given."""
    row: dict[str, Any] = {}
    for name, result in ((metrics or {}).get("diagnosis") or {}).items():
        for key in SCORE_FIELDS:
            value = result.get(key)
            row[f"diagnosis_{name}_{key}"] = math.nan if value is None and key not in (
                "diagnosed", "final", "correct") else value
        row[f"diagnosis_{name}_error"] = result.get("error")
    return row


def _fault_label(config: Mapping[str, Any] | None) -> str | None:
    """The first fault as a diagnoser names it; "none" for a healthy run (or size 0)."""
    if config is None:
        return None
    faults = [upgraded_entry(f) for f in config.get("faults", [])]
    acting = faults and (faults[0].get("mode") == "stuck"
                         or float(faults[0].get("magnitude") or 0.0) != 0.0)
    truth = fault_truth(faults[0] if acting else None)
    if truth.fault_type == "none":
        return "none"
    mode = f" ({truth.mode})" if truth.mode else ""
    return f"{truth.fault_type} {truth.location}{mode}"


def _scenario_columns(config: Mapping[str, Any] | None, actuators: list[str]) -> dict[str, Any]:
    row: dict[str, Any] = {}
    faults = {f["actuator"]: f for f in map(upgraded_entry, (config or {}).get("faults", []))
              if fault_types.get(f["type"]).leakage}
    for name in actuators:
        fault = faults.get(name)
        row[f"fault_final_{name}"] = float(fault["magnitude"]) if fault else 0.0
        row[f"fault_profile_{name}"] = fault["profile"] if fault else None
        row[f"fault_onset_{name}"] = float(fault["onset"]) if fault else math.nan
    sizes = {name: row[f"fault_final_{name}"] for name in actuators}
    biggest = max(sizes, key=lambda name: sizes[name], default=None)
    if config is None:
        row.update(fault_size=math.nan, fault_actuator=None, fault_profile=None)
    elif biggest is None or sizes[biggest] <= 0.0:
        row.update(fault_size=0.0, fault_actuator="none", fault_profile="none")
    else:
        row.update(fault_size=sizes[biggest], fault_actuator=biggest,
                   fault_profile=faults[biggest]["profile"])
    threshold = (config or {}).get("controller", {}).get("detection_threshold")
    row["detection_threshold"] = (
        _number(threshold) if not isinstance(threshold, list) else json.dumps(threshold)
    )
    row["position_std"] = _number((config or {}).get("noise", {}).get("position_std"))
    return row


def _metric_columns(
    metrics: Mapping[str, Any] | None, actuators: list[str], joints: list[str],
    sizes: Mapping[str, float],
) -> dict[str, Any]:
    m = metrics or {}
    row: dict[str, Any] = {}
    for window in WINDOWS:
        for joint in joints:
            stats = m.get(window, {}).get(joint, {})
            for metric in METRICS:
                row[f"{window}_{joint}_{metric}"] = _number(stats.get(metric))
    alarms = 0
    for name in actuators:
        det = m.get("detection", {}).get(name) or {}
        status = det.get("status")
        healthy = sizes.get(name, 0.0) <= 0.0
        false_alarm = bool(det.get("false_alarm")) or (status == "detected" and healthy)
        if healthy and status in ("detected", "missed"):  # a fault of size 0 is no fault
            status = "false_alarm" if status == "detected" else "quiet"
        alarms += false_alarm
        row[f"detection_status_{name}"] = status
        row[f"detection_time_{name}"] = _number(det.get("detection_time"))
        row[f"detection_delay_{name}"] = _number(det.get("delay"))
        row[f"false_alarm_{name}"] = false_alarm if metrics else None
    row["false_alarms"] = alarms if metrics else math.nan
    for name in actuators:
        ident = m.get("identification", {}).get(name) or {}
        row[f"identification_relative_{name}"] = _number(ident.get("relative"))
        row[f"identification_mean_relative_{name}"] = _number(ident.get("mean_relative"))
    peaks = []
    for name in actuators:
        peak = m.get("transient_peak", {}).get(name) or {}
        for joint in joints:
            row[f"transient_peak_{name}_{joint}"] = _number(peak.get(joint))
            peaks.append(row[f"transient_peak_{name}_{joint}"])
    finite = [p for p in peaks if not math.isnan(p)]
    row["transient_peak"] = max(finite) if finite else math.nan
    row["sim_wall_time"] = _number(m.get("wall_time"))
    row["real_time_factor"] = _number(m.get("real_time_factor"))
    return row


def results_table(records: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """One row per run record (columns in the module docstring)."""
    actuators = _actuators(records)
    joints: dict[str, None] = {}
    for record in records:
        for joint in (record.get("metrics") or {}).get("healthy", {}):
            joints[joint] = None
    swept: dict[str, None] = {}
    for record in records:
        for key in record.get("values", {}):
            if key != "controller":
                swept[key] = None
    rows = []
    for record in records:
        values = record.get("values", {})
        row: dict[str, Any] = {
            "run_id": record["id"], "index": record.get("index"), "status": record["status"],
            "error": record.get("error"), "controller": record.get("controller"),
        }
        for key in swept:
            value = values.get(key)
            row[key] = json.dumps(value) if isinstance(value, dict | list) else value
        scenario = _scenario_columns(record.get("config"), actuators)
        row.update(scenario)
        row.update(_fault_columns(record.get("config"), record.get("metrics")))
        row["fault_label"] = _fault_label(record.get("config"))
        row.update(_diagnosis_columns(record.get("metrics")))
        sizes = {a: scenario[f"fault_final_{a}"] for a in actuators}
        row.update(_metric_columns(record.get("metrics"), actuators, list(joints), sizes))
        row["wall_time"] = _number(record.get("wall_time"))
        rows.append(row)
    return pd.DataFrame(rows)


def write_table(out: str | Path, records: Sequence[Mapping[str, Any]]) -> list[Path]:
    """Write ``out/results.csv`` and ``out/results.parquet`` (if pyarrow is installed).

    Returns:
        The files written.
    """
    out = Path(out)
    table = results_table(records)
    written = [write_bytes_atomic(out / TABLE_CSV, table.to_csv(index=False).encode())]
    try:
        import pyarrow  # noqa: F401  (lazy: the `dist` extra)
    except ImportError:
        return written
    fd, tmp = tempfile.mkstemp(dir=out, prefix=f".{TABLE_PARQUET}.", suffix=".tmp")
    os.close(fd)
    try:
        table.to_parquet(tmp, index=False)
        written.append(write_bytes_atomic(out / TABLE_PARQUET, Path(tmp).read_bytes()))
    finally:
        Path(tmp).unlink(missing_ok=True)
    return written


def load_table(out: str | Path) -> pd.DataFrame:
    """The results table of a sweep directory (parquet if readable, else CSV).

    Raises:
        FileNotFoundError: If neither file exists.
    """
    out = Path(out)
    if (out / TABLE_PARQUET).exists():
        try:
            return pd.read_parquet(out / TABLE_PARQUET)
        except ImportError:
            pass
    if (out / TABLE_CSV).exists():
        return pd.read_csv(out / TABLE_CSV)
    raise FileNotFoundError(
        2, f"no {TABLE_PARQUET} or {TABLE_CSV}; run `hydftc sweep` with --out {out} first",
        str(out),
    )
