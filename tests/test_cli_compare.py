"""The ``hydftc compare`` command (hydftc.cli.compare): one real tiny comparison."""

import json
import os
import signal
import subprocess
import sys

import pytest
from command_line import CONFIG, TINY, run_main
from short_scenarios import (
    EXAMPLE_ROBOT,
    FAULT_EXAMPLES,
    PAPER_FIG,
    PUMP_SUPPLY,
    SHORT_FIG,
    SUPPLY_FAULT_TYPES,
    cli_overrides,
)

from hydftc.core.atomic import _host
from hydftc.faults import fault_types


@pytest.fixture(scope="module")
def tiny_compare(tmp_path_factory):
    """One real `compare --json` of all three controllers (shared by the tests below)."""
    path = tmp_path_factory.mktemp("compare") / "out" / "compare.json"
    code, out, err = run_main(["compare", CONFIG, "--jobs", "2", "--json", str(path), *TINY])
    return code, out, err, path


def test_scenario_errors_stop_a_parallel_compare_in_one_line():
    # The fault's actuator is only checked when the scenario is built (once, before workers).
    bad = ["--set", 'faults=[{actuator="elbow", onset=0.15, final=1e-9}]']
    code, _, err = run_main(["compare", CONFIG, "--jobs", "2", *TINY[:6], *bad])
    assert code == 2
    last = err.splitlines()[-1]
    assert last.startswith("hydftc: error: ") and "faults[0].actuator = 'elbow'" in last
    assert "Traceback" not in err


def _tables(out: str) -> str:
    """A comparison's printed output without its real-time factors (wall-clock figures)."""
    return "\n".join(line for line in out.splitlines() if "real-time factor" not in line)


def test_serial_and_parallel_compare_print_the_same_tables(tiny_compare):
    _, parallel, _, _ = tiny_compare  # --jobs 2
    code, serial, err = run_main(["compare", CONFIG, "--jobs", "1", *TINY])
    assert code == 0, err
    assert _tables(serial) == _tables(parallel)
    assert "Table 3." in serial and "real-time factor: proposed" in serial


def test_compare_output(tiny_compare):
    code, out, err, _ = tiny_compare
    assert code == 0, err
    assert "Table 6. RMSE of the tracking errors [deg]" in out
    assert "Orderings claimed by the paper" in out and "ordering checks pass" in out
    # not the paper's scenario (0.3 s): our values alone, no ratio to the paper's
    assert "note: not the paper's Tables 3-6 scenario" in out and "cells: ours\n" in out
    assert "ours/paper" not in out
    assert out.startswith("note: not the paper's Tables 3-6 scenario")
    assert err == ""  # no progress when stderr is not a terminal


def test_compare_json_layout(tiny_compare):
    path = tiny_compare[3]
    doc = json.loads(path.read_text())
    assert set(doc) == {"config", "hydftc_version", "controllers", "orderings", "ratio_range"}
    assert doc["config"]["simulation"]["duration"] == 0.3
    assert list(doc["controllers"]) == ["proposed", "bc2", "bca"]
    for entry in doc["controllers"].values():
        for window in ("healthy", "faulty"):
            assert set(entry[window]) == {"joint1", "joint2"}
            stats = entry[window]["joint1"]
            assert set(stats) == {"max", "mean", "std", "rmse"}
            assert stats["rmse"] ** 2 == pytest.approx(stats["mean"] ** 2 + stats["std"] ** 2)
        assert set(entry["detection"]) == {"hip_cylinder", "knee_cylinder"}
        assert set(entry["transient_peak"]["knee_cylinder"]) == {"onset", "joint1", "joint2"}
        assert entry["wall_time"] > 0 and entry["real_time_factor"] > 0
    bca, bc2 = doc["controllers"]["bca"], doc["controllers"]["bc2"]
    assert bca["detection"]["hip_cylinder"]["status"] == "not_applicable"
    assert bc2["detection"]["hip_cylinder"]["status"] == "missed"
    assert bc2["identification"]["hip_cylinder"] is None
    assert bca["identification"]["hip_cylinder"]["relative"] >= 0
    # 0.3 s is not the paper's scenario: no ordering claims, no ratios to its tables
    assert doc["orderings"] == [] and doc["ratio_range"] is None
    assert [p.name for p in path.parent.iterdir()] == ["compare.json"]  # atomic, no temp files


def test_fault_examples_cover_every_registered_type():
    assert sorted(FAULT_EXAMPLES) == sorted(fault_types.names())


@pytest.mark.parametrize("fault_type", fault_types.names())
def test_compare_runs_with_every_fault_type(fault_type, tmp_path):
    """``compare`` with one fault of each registered type (sensor faults have no actuator)."""
    entry = FAULT_EXAMPLES[fault_type]
    path = tmp_path / "compare.json"
    supply = PUMP_SUPPLY if fault_type in SUPPLY_FAULT_TYPES else {}
    overrides = {**SHORT_FIG, **supply, "faults": [entry]}
    if fault_type in EXAMPLE_ROBOT:
        overrides["robot.urdf"] = EXAMPLE_ROBOT[fault_type]
    code, out, err = run_main(["compare", str(PAPER_FIG), "--jobs", "1", "--json", str(path),
                               *cli_overrides(overrides)])
    assert code == 0, err
    assert "Traceback" not in out + err
    assert "note: not the paper's Tables 3-6 scenario" in out  # not the paper's faults
    doc = json.loads(path.read_text())
    assert list(doc["controllers"]) == ["proposed", "bc2", "bca"]
    for metrics in doc["controllers"].values():
        (outcome,) = metrics["fault_outcomes"]
        assert outcome["type"] == fault_type and outcome["onset"] == entry["onset"]
        if fault_type != "internal_leakage":  # the paper's fault has the tables above instead
            assert f"{fault_type} {outcome['target']}" in out  # its row of the outcome table


# A compare that blocks inside its first record's write, its temporary file half written.
_BLOCKED_COMPARE = """
import sys, time
import hydftc.results.record
from hydftc import cli

original, written = hydftc.results.record._write_dataset, []

def blocking(group, name, data, attrs):
    original(group, name, data, attrs)
    written.append(name)
    if len(written) == 3:
        group.file.flush()
        print("ready", flush=True)
        time.sleep(120)

hydftc.results.record._write_dataset = blocking
cli.main(sys.argv[1:])
"""


def test_compare_after_a_killed_compare_leaves_no_temporary(tmp_path):
    """kill -9 mid-write leaves a temporary; the next compare into DIR removes it, and only it."""
    out = tmp_path / "records"
    args = ["compare", CONFIG, "--jobs", "1", "--quiet", "--out", str(out), *TINY]
    writer = subprocess.Popen([sys.executable, "-c", _BLOCKED_COMPARE, *args],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert writer.stdout.readline() == "ready\n"
    finally:
        os.kill(writer.pid, signal.SIGKILL)  # no cleanup runs
        writer.wait(timeout=30)
    (stale,) = os.listdir(out)
    assert stale.startswith(f".proposed.h5.hydftc-{_host()}-{writer.pid}-")
    assert stale.endswith(".tmp") and (out / stale).stat().st_size > 0
    kept = [f".bc2.h5.hydftc-{_host()}-{os.getpid()}-live_1.tmp",  # a live writer's
            f".bca.h5.hydftc-elsewhere-{writer.pid}-remote_1.tmp",  # another machine's
            ".proposed.h5.x7y8z9.tmp", "notes.tmp"]  # not ours
    for name in kept:
        (out / name).write_text("someone else's")
    code, _, err = run_main(args)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(["bc2.h5", "bca.h5", "proposed.h5", *kept])
