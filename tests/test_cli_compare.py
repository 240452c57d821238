"""The ``hydftc compare`` command (hydftc.cli.compare): one real tiny comparison."""

import json

import pytest
from command_line import CONFIG, TINY, run_main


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
    assert "ours/paper over 48 cells" in out
    assert out.startswith("note: duration, windows or fault onsets differ from the paper's")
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
    assert len(doc["orderings"]) == 32
    assert set(doc["orderings"][0]) == {"claim", "measured", "passed"}
    lo, hi = doc["ratio_range"]
    assert 0 < lo <= hi
    assert [p.name for p in path.parent.iterdir()] == ["compare.json"]  # atomic, no temp files
