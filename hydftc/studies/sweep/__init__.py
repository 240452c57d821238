"""Parameter sweeps over fault scenarios: studies, local or Dask execution, result tables.

A study file (`hydftc.studies.sweep.study`) expands into runs with stable ids; `run_sweep` executes
the
missing ones (`hydftc.studies.sweep.execute`), writes one result file per run and rebuilds the table
(`hydftc.studies.sweep.results`); `write_report` draws the summary (`hydftc.studies.sweep.report`).
"""

from hydftc.studies.sweep.execute import SweepSummary, WorkerError, execute_run, run_sweep
from hydftc.studies.sweep.results import (
    finished_ids,
    load_runs,
    load_table,
    results_table,
    write_table,
)
from hydftc.studies.sweep.study import Axis, Run, Study, check_key, expand_study, load_study

__all__ = [
    "Axis",
    "Run",
    "Study",
    "SweepSummary",
    "WorkerError",
    "check_key",
    "execute_run",
    "expand_study",
    "finished_ids",
    "load_runs",
    "load_study",
    "load_table",
    "results_table",
    "run_sweep",
    "write_report",
    "write_table",
]


def __getattr__(name: str):
    if name == "write_report":  # lazy: matplotlib only for reports
        from hydftc.studies.sweep.report import write_report

        return write_report
    raise AttributeError(f"module 'hydftc.studies.sweep' has no attribute {name!r}")
