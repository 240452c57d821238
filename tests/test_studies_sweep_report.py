"""Sweep reports: rates, failure table, figures and the Markdown summary."""

import io
import re
from pathlib import Path

import pandas as pd
import pytest

from hydftc import cli
from hydftc.studies.sweep.execute import run_sweep
from hydftc.studies.sweep.report import FIGURES, detection_rates, failure_table
from hydftc.studies.sweep.study import load_study

SMOKE = Path(__file__).parent.parent / "configs" / "sweep_smoke.toml"


def frame(other="bc2"):
    rows = []
    for ctrl, rmse, status in (("proposed", 0.2, "ok"), (other, 0.9, "ok"), (other, 0.1, "failed")):
        for final, det in ((0.0, "false_alarm"), (1e-9, "detected")):
            rows.append({
                "run_id": f"{ctrl}{final}{status}", "status": status, "controller": ctrl,
                "error": None if status == "ok" else "diverged",
                "fault_final_hip": final, "fault_size": final,
                "fault_actuator": "hip" if final else "none",
                "fault_profile": "step" if final else "none", "detection_status_hip": det,
                "false_alarms": int(det == "false_alarm"), "detection_threshold": 2e4,
                "position_std": 0.0, "faulty_joint1_rmse": rmse, "wall_time": 1.0,
            })
    return pd.DataFrame(rows)


def test_detection_rates():
    rates = detection_rates(frame("mine")).set_index("controller")
    assert rates.loc["proposed", "detection_rate"] == 1.0
    assert rates.loc["proposed", "false_alarm_rate"] == 0.5
    assert rates.loc["mine", "runs"] == 2  # the failed runs are left out
    # bc2 has no detector (s = 0): not a point of the ROC, whatever its table says
    assert set(detection_rates(frame()).controller) == {"proposed"}


def test_failure_table_counts_failed_and_over_limit_runs():
    table = failure_table(frame(), rmse_limit=0.5)
    assert table.loc["hip / step / 1", "proposed"] == "0/1"
    assert table.loc["hip / step / 1", "bc2"] == "2/2"  # one over the limit, one failed
    assert failure_table(frame(), rmse_limit=1.0).loc["none / none / 0", "bc2"] == "1/2"


@pytest.fixture(scope="module")
def smoke_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    run_sweep(load_study(SMOKE), out, jobs=2, stream=io.StringIO())
    return out


def test_report_command_writes_figures_and_readme(smoke_dir, tmp_path, capsys):
    assert cli.main(["report", str(smoke_dir), "--out", str(tmp_path / "rep")]) == 0
    assert "wrote 6 files" in capsys.readouterr().out
    for name in FIGURES.values():
        data = (tmp_path / "rep" / name).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 5000
    text = (tmp_path / "rep" / "README.md").read_text()
    for name in FIGURES.values():
        assert f"]({name})" in text
    assert "4 runs, 4 finished, 0 failed" in text
    assert "hydftc sweep" in text and "hydftc report" in text
    assert "| proposed |" in text
    assert pd.read_csv(tmp_path / "rep" / "results.csv").shape[0] == 4


def test_report_without_table_is_an_error(tmp_path, capsys):
    assert cli.main(["report", str(tmp_path)]) == 1
    assert "run `hydftc sweep` with --out" in capsys.readouterr().err


@pytest.mark.parametrize(("name", "data", "pattern"), [
    ("results.parquet", b"PAR1 this is not parquet PAR1",
     r"results\.parquet: damaged results table \(.+\); rerun the same `hydftc sweep` command"),
    ("results.csv", b"controller,status\n\"unterminated\n",
     r"results\.csv: damaged results table"),
    ("results.csv", b"a,b\n1,2\n",
     r"results\.csv: not a hydftc results table \(no column controller, status\)"),
])
def test_damaged_table_is_one_line(tmp_path, capsys, name, data, pattern):
    (tmp_path / name).write_bytes(data)
    assert cli.main(["report", str(tmp_path), "--out", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and re.search(pattern, err), err


@pytest.mark.parametrize("data", [b"{not json", b"[1, 2]", b"\xff\xfe{}"])
def test_damaged_study_file_is_one_line(tmp_path, capsys, data):
    frame().to_csv(tmp_path / "results.csv", index=False)
    (tmp_path / "study.json").write_bytes(data)
    assert cli.main(["report", str(tmp_path), "--out", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "study.json: damaged study file" in err, err


DIAGNOSIS_SMOKE = Path(__file__).parent.parent / "configs" / "sweep_diagnosis_smoke.toml"


@pytest.fixture(scope="module")
def diagnosis_report(tmp_path_factory):
    """The small study over fault types with diagnosers, swept and reported: README text."""
    out = tmp_path_factory.mktemp("diagnosis")
    run_sweep(load_study(DIAGNOSIS_SMOKE), out, jobs=1, stream=io.StringIO())
    assert cli.main(["report", str(out), "--out", str(out / "rep")]) == 0
    return (out / "rep" / "README.md").read_text(), pd.read_csv(out / "rep" / "results.csv")


def test_the_report_of_typed_faults_speaks_diagnosis(diagnosis_report):
    text, df = diagnosis_report
    assert (df["status"] == "ok").all()
    # the generic sections name the typed cases, not "none / none / 0"
    assert "| pressure_sensor bias, knee_cylinder cap pressure sensor 1.6e+06 |" in text
    assert "none / none / 0" not in text
    roc = text.split("## False alarms, threshold and noise")[1].split("## Which")[0]
    assert "| bc2 |" not in roc  # bc2 has no detector
    # the confusion per diagnoser: the paper's detector calls the pressure-sensor bias a leak
    proposed = df[df.controller == "proposed"].set_index("fault_label")
    leak, bias = "internal_leakage knee_cylinder", "pressure_sensor knee_cylinder cap (bias)"
    assert proposed.loc[leak, "diagnosis_leakage_only_diagnosed"] == leak
    assert proposed.loc[bias, "diagnosis_leakage_only_diagnosed"] == leak  # a misdiagnosis
    assert "### Confusion, `residual_bank` (runs of every controller)" in text
    assert (df.loc[df.fault_label == "pressure_sensor knee_cylinder cap (bias)",
                   "diagnosis_residual_bank_diagnosed"]
            == "pressure_sensor knee_cylinder cap (bias)").all()
    assert "## Do no harm and help, against bc2" in text
    assert "| proposed | " in text.split("## Do no harm and help, against bc2")[1]
