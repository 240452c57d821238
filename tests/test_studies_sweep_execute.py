"""Running studies: resume redoes nothing finished, failures are recorded, Dask == local."""

import io
from pathlib import Path

import numpy as np
import pytest

import hydftc.simulation
from hydftc import cli
from hydftc.core.errors import SimulationError
from hydftc.studies.sweep import execute
from hydftc.studies.sweep.results import finished_ids, load_table, run_file
from hydftc.studies.sweep.study import load_study

REPO = Path(__file__).parent.parent
SMOKE = REPO / "configs" / "sweep_smoke.toml"


def numeric_columns(table):
    return [c for c in table.columns if c.startswith(("healthy_", "faulty_", "detection_delay",
                                                     "identification_", "transient_peak"))]


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    summary = execute.run_sweep(load_study(SMOKE), out, jobs=2, stream=io.StringIO())
    return out, summary


def test_local_sweep_writes_every_run_and_the_table(local_sweep):
    out, summary = local_sweep
    runs = load_study(SMOKE).expand()
    assert summary.total == 4 and summary.skipped == 0 and summary.failed == 0
    assert sorted(summary.executed) == sorted(r.id for r in runs)
    assert finished_ids(out) == {r.id for r in runs}
    table = load_table(out)
    assert list(table["run_id"]) == [r.id for r in runs]
    assert (table["status"] == "ok").all()
    assert np.isfinite(table["faulty_joint2_rmse"]).all()


def test_resume_after_interrupt_redoes_only_the_missing_runs(tmp_path, monkeypatch):
    study = load_study(SMOKE)
    ids = [r.id for r in study.expand()]
    seen = []

    def stop_after_two(record):
        seen.append(record["id"])
        if len(seen) == 2:
            raise KeyboardInterrupt  # as Ctrl-C between two results

    with pytest.raises(KeyboardInterrupt):
        execute.run_sweep(study, tmp_path, jobs=2, stream=io.StringIO(),
                          on_result=stop_after_two)
    assert finished_ids(tmp_path) == set(seen)
    assert len(load_table(tmp_path)) == 2  # the table is rebuilt even when interrupted
    stamps = {i: run_file(tmp_path, i).stat().st_mtime_ns for i in seen}

    executed = []
    real = execute.execute_run

    def counting(run, backend="compiled"):
        executed.append(run.id)
        return real(run, backend)

    monkeypatch.setattr(execute, "execute_run", counting)
    summary = execute.run_sweep(study, tmp_path, jobs=1, stream=io.StringIO())
    missing = [i for i in ids if i not in seen]
    assert executed == missing
    assert list(summary.executed) == missing and summary.skipped == 2
    assert {i: run_file(tmp_path, i).stat().st_mtime_ns for i in seen} == stamps
    table = load_table(tmp_path)
    assert list(table["run_id"]) == ids and (table["status"] == "ok").all()

    executed.clear()  # a third time: nothing to do
    assert execute.run_sweep(study, tmp_path, jobs=1, stream=io.StringIO()).executed == ()
    assert executed == []


def test_a_deleted_run_file_is_redone(local_sweep, tmp_path):
    out, _ = local_sweep
    import shutil

    shutil.copytree(out, tmp_path / "copy")
    victim = load_study(SMOKE).expand()[1].id
    run_file(tmp_path / "copy", victim).unlink()
    run_file(tmp_path / "copy", load_study(SMOKE).expand()[2].id).write_text('{"id": "trunc')
    summary = execute.run_sweep(load_study(SMOKE), tmp_path / "copy", jobs=1,
                                stream=io.StringIO())
    assert summary.skipped == 2 and len(summary.executed) == 2
    assert victim in summary.executed


FAILING = """
[study]
base = "{base}"
[overrides]
"simulation.duration" = 0.3
"metrics.healthy_window" = [0.05, 0.1]
"metrics.faulty_window" = [0.15, 0.3]
faults = [{{ actuator = "hip_cylinder", profile = "step", onset = 0.1, final = 1e-9 }}]
[[axis]]
key = "faults[0].actuator"
values = ["hip_cylinder", "elbow_cylinder"]
[[axis]]
key = "simulation.plant_step"
values = [5e-5, 5e-4]
[[axis]]
key = "controller"
values = ["proposed", "bc2"]
"""


def test_failing_runs_are_recorded_and_the_rest_complete(tmp_path, monkeypatch):
    path = tmp_path / "failing.toml"
    path.write_text(FAILING.format(base=(REPO / "configs" / "paper_tables.toml").as_posix()))
    real = hydftc.results.run_result.simulate

    def diverging_bc2(scenario, controller, backend="compiled"):
        if controller == "bc2":
            raise SimulationError("bc2: pressure P1 of hip_cylinder diverged at t = 0.2 s")
        return real(scenario, controller, backend)

    monkeypatch.setattr(hydftc.results.run_result, "simulate", diverging_bc2)
    summary = execute.run_sweep(load_study(path), tmp_path / "out", jobs=1,
                                stream=io.StringIO())
    table = load_table(tmp_path / "out").set_index("run_id")
    assert summary.total == 8 and len(table) == 8 and summary.failed == 7
    ok = table[table["status"] == "ok"]
    assert len(ok) == 1 and ok["controller"].iloc[0] == "proposed"
    assert np.isfinite(ok["faulty_joint1_rmse"]).all()
    errors = table.loc[table["status"] == "failed", "error"]
    assert errors.str.contains("diverged at t = 0.2 s").sum() == 1  # SimulationError
    unknown = "faults[0].actuator = 'elbow_cylinder' (type 'internal_leakage') is not allowed"
    assert errors.str.contains(unknown, regex=False).sum() == 2  # at build
    assert errors.str.contains("must not exceed").sum() == 4  # invalid at expansion


def test_cli_sweep_prints_count_and_progress(tmp_path, capsys):
    code = cli.main(["sweep", str(SMOKE), "--out", str(tmp_path), "--jobs", "1"])
    captured = capsys.readouterr()
    assert code == 0
    assert captured.out.startswith("smoke: 4 runs\n")
    assert "ran 4 runs (0 failed), skipped 0" in captured.out
    assert captured.err == ""  # no progress when stderr is not a terminal
    assert cli.main(["sweep", str(SMOKE), "--out", str(tmp_path)]) == 0
    assert "ran 0 runs (0 failed), skipped 4" in capsys.readouterr().out


def test_dask_cluster_gives_the_same_table(local_sweep, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _ = local_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        summary = execute.run_sweep(load_study(SMOKE), tmp_path, stream=io.StringIO(),
                                    scheduler=cluster.scheduler_address)
    assert summary.failed == 0 and len(summary.executed) == 4
    local, dask = load_table(out), load_table(tmp_path)
    assert list(dask["run_id"]) == list(local["run_id"])
    assert list(dask["status"]) == list(local["status"])
    columns = numeric_columns(local)
    assert len(columns) > 20
    np.testing.assert_allclose(dask[columns].to_numpy(float), local[columns].to_numpy(float),
                               rtol=1e-12, atol=1e-12, equal_nan=True)


def test_progress_lines_when_asked(tmp_path):
    stream = io.StringIO()
    execute.run_sweep(load_study(SMOKE), tmp_path, jobs=1, progress=True, stream=stream)
    assert "4 runs, 0 already done, 4 to run" in stream.getvalue()
    assert "4/4 done (0 failed), 0 remaining" in stream.getvalue()
