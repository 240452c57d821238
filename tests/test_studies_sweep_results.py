"""Result files and the table: atomic writes, damaged files, columns and derived values."""

import math

import pytest

from hydftc.studies.sweep.results import (
    finished_ids,
    read_run,
    results_table,
    run_file,
    write_bytes_atomic,
    write_run,
    write_table,
)


def record(run_id, final, status="detected", index=0):
    config = {"faults": [{"actuator": "hip", "profile": "step", "onset": 1.0, "final": final}],
              "controller": {"detection_threshold": 2e4}, "noise": {"position_std": 0.0}}
    stats = {"max": 1.0, "mean": 0.5, "std": 0.1, "rmse": 0.6}
    metrics = {
        "healthy": {"joint1": stats}, "faulty": {"joint1": {**stats, "rmse": 0.7}},
        "detection": {
            "hip": {"onset": 1.0, "detection_time": 1.2, "delay": 0.2, "false_alarm": False,
                    "status": status},
            "knee": {"onset": None, "detection_time": 0.5, "delay": None, "false_alarm": True,
                     "status": "false_alarm"},
        },
        "identification": {"hip": {"absolute": 1e-11, "relative": 0.05, "mean_relative": -0.01},
                           "knee": None},
        "transient_peak": {"hip": {"onset": 1.0, "joint1": 0.9}},
        "wall_time": 1.0, "real_time_factor": 2.0,
    }
    return {"id": run_id, "index": index, "controller": "proposed",
            "values": {"faults[0].final": final}, "status": "ok", "error": None,
            "metrics": metrics, "config": config, "wall_time": 1.5}


def test_table_columns_and_derived_values():
    table = results_table([record("a", 1e-9), record("b", 0.0, index=1),
                           {"id": "c", "index": 2, "controller": "bc2", "values": {},
                            "status": "failed", "error": "boom", "metrics": None,
                            "config": None, "wall_time": 0.1}])
    a, b, c = (table.iloc[i] for i in range(3))
    assert a["faulty_joint1_rmse"] == 0.7 and a["healthy_joint1_max"] == 1.0
    assert a["detection_delay_hip"] == pytest.approx(0.2)
    assert a["fault_size"] == 1e-9 and a["fault_actuator"] == "hip"
    assert a["false_alarms"] == 1  # the knee alarm
    assert a["identification_relative_hip"] == 0.05
    assert math.isnan(a["identification_relative_knee"])
    assert a["transient_peak_hip_joint1"] == 0.9 and a["transient_peak"] == 0.9
    # a fault of size 0 is no fault: its detection is a false alarm
    assert b["detection_status_hip"] == "false_alarm" and b["false_alarms"] == 2
    assert b["fault_actuator"] == "none"
    assert c["status"] == "failed" and c["error"] == "boom"
    assert math.isnan(c["faulty_joint1_rmse"])
    assert table.columns[:6].tolist() == ["run_id", "index", "status", "error", "controller",
                                          "faults[0].final"]


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    write_run(tmp_path, record("a", 1e-9))
    assert [p.name for p in (tmp_path / "runs").iterdir()] == ["a.json"]
    assert read_run(run_file(tmp_path, "a"))["id"] == "a"
    write_bytes_atomic(tmp_path / "x.bin", b"123")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs", "x.bin"]


def test_damaged_files_do_not_count_as_finished(tmp_path):
    write_run(tmp_path, record("a", 1e-9))
    (tmp_path / "runs" / "b.json").write_text('{"id": "b", "sta')
    (tmp_path / "runs" / "c.json").write_text('[1, 2]')
    assert finished_ids(tmp_path) == {"a"}
    assert read_run(tmp_path / "runs" / "missing.json") is None


def test_write_table_csv_and_parquet(tmp_path):
    pd = pytest.importorskip("pandas")
    written = write_table(tmp_path, [record("a", 1e-9), record("b", 0.0, index=1)])
    assert {p.name for p in written} >= {"results.csv"}
    csv = pd.read_csv(tmp_path / "results.csv")
    assert list(csv["run_id"]) == ["a", "b"]
    if (tmp_path / "results.parquet").exists():
        parquet = pd.read_parquet(tmp_path / "results.parquet")
        assert parquet["faulty_joint1_rmse"].tolist() == [0.7, 0.7]
