"""Report: ordering checks, ratio range, Markdown document, atomic writes (synthetic metrics)."""

import pytest

from hydftc.analysis.metrics import (
    Detection,
    FaultFigures,
    Identification,
    RunMetrics,
    TransientPeak,
    WindowStats,
)
from hydftc.analysis.paper import TABLES
from hydftc.analysis.report import (
    cells,
    check_orderings,
    comparison_text,
    deviations,
    ratio_range,
    reproduction_markdown,
    scenario_comparison_text,
)

CONFIG = {
    "simulation": {"duration": 100.0, "controller_period": 2e-4, "plant_step": 5e-5,
                   "integrator": "rk4", "record_period": 1e-3},
    "disturbances": {"matched": {"interpretation": "pressure_rate"}},
    "controller": {"detection_threshold": 2e4, "detection_ignore_until": 5.0,
                   "detection_hold_time": 0.0},
    "metrics": {"healthy_window": [10.0, 40.0], "faulty_window": [70.0, 100.0],
                "transient_window": 5.0},
    "faults": [{"actuator": "hip_cylinder", "profile": "exponential", "onset": 40.0,
                "final": 1.5e-9}],
}


def metrics_from(controller: str, scale: float = 1.0) -> RunMetrics:
    """RunMetrics holding the paper's values of `controller`, times `scale`."""
    def window(w):
        return tuple(
            WindowStats(*(scale * TABLES[m][controller][w][j] for m in TABLES), samples=10)
            for j in range(2)
        )

    faults = FaultFigures(
        detection=(Detection("hip_cylinder", 40.0, 40.01, 0.01, False, "detected"),
                   Detection("knee_cylinder", None, None, None, False, "quiet")),
        identification=(Identification("hip_cylinder", 1e-10, 0.07, -0.01), None),
        transient=(TransientPeak("hip_cylinder", 40.0, (0.5, 0.7)),),
    )
    return RunMetrics(window("healthy"), window("faulty"), faults, 60.0, 1.7)


@pytest.fixture
def paper_results():
    return {name: metrics_from(name) for name in ("proposed", "bc2", "bca")}


@pytest.fixture
def bad_results():
    # BC2 three times worse than the paper everywhere: healthy "equal" claims fail.
    return {"proposed": metrics_from("proposed"), "bc2": metrics_from("bc2", 3.0),
            "bca": metrics_from("bca")}


def test_paper_values_pass_every_ordering(paper_results):
    checks = check_orderings(paper_results)
    assert len(checks) == 2 * 4 * 2 * 2  # window x metric x joint x claim
    assert all(c.passed for c in checks), [c.claim for c in checks if not c.passed]
    first = checks[0]
    assert first.claim == "healthy max joint 1: proposed = bc2 within 5%"
    assert first.measured == {"proposed": 0.2383, "bc2": 0.2382}


def test_failing_orderings_are_reported(bad_results):
    failed = {c.claim for c in check_orderings(bad_results) if not c.passed}
    assert "healthy rmse joint 2: proposed = bc2 within 5%" in failed
    assert "healthy rmse joint 2: proposed and bc2 beat bca" in failed
    assert "faulty rmse joint 2: proposed and bca beat bc2" not in failed
    assert "faulty max joint 1: proposed = bca within 5%" not in failed


def test_a_tie_is_not_a_win(paper_results):
    tied = dict(paper_results)
    # BCA's healthy max of joint 2 equal to proposed / BC2 up to 0.1 %.
    healthy = list(tied["bca"].healthy)
    healthy[1] = WindowStats(0.3760, healthy[1].mean, healthy[1].std, healthy[1].rmse, 10)
    tied["bca"] = RunMetrics(tuple(healthy), tied["bca"].faulty, tied["bca"].faults)
    failed = [c.claim for c in check_orderings(tied) if not c.passed]
    assert failed == ["healthy max joint 2: proposed and bc2 beat bca"]


def test_orderings_skip_missing_controllers(paper_results):
    assert check_orderings({"proposed": paper_results["proposed"]}) == []


def test_ratio_range_and_deviations(paper_results, bad_results):
    compared = cells(paper_results)
    assert len(compared) == 48
    assert ratio_range(compared) == pytest.approx((1.0, 1.0))
    assert deviations(compared) == []
    bad = cells(bad_results)
    assert ratio_range(bad) == pytest.approx((1.0, 3.0))
    outside = deviations(bad)
    assert len(outside) == 16 and {c.controller for c in outside} == {"bc2"}
    assert ratio_range([]) is None


def test_comparison_text(bad_results):
    text = comparison_text(bad_results)
    assert "Table 3. Maximum of the tracking errors [deg]" in text
    assert "0.7146  (0.2382, 3.00)" in text  # bc2 healthy max joint 1, ours 3 x paper
    assert "[FAIL] healthy max joint 1: proposed = bc2 within 5%" in text
    assert "16 cells outside a factor 2" in text
    assert "hip_cylinder" in text and "detected" in text


def test_paper_values_only_beside_the_paper_scenario(bad_results):
    """`hydftc compare` on another scenario (e.g. the excavator's slew and boom) shows ours only."""
    paper = {**CONFIG, "faults": [
        {"actuator": "hip_cylinder", "profile": "exponential", "onset": 40.0, "final": 1.5e-9},
        {"actuator": "knee_cylinder", "profile": "exponential", "onset": 60.0, "final": 7e-10},
    ]}
    excavator = {**CONFIG, "faults": [
        {"actuator": "slew_motor", "profile": "step", "onset": 40.0, "final": 1e-9},
        {"actuator": "boom_cylinder", "profile": "step", "onset": 60.0, "final": 1e-9},
    ]}
    beside = scenario_comparison_text(paper, bad_results)
    assert "0.7146  (0.2382, 3.00)" in beside and "16 cells outside a factor 2" in beside
    alone = scenario_comparison_text(excavator, bad_results)
    assert alone.startswith("note: not the paper's Tables 3-6 scenario")
    assert "0.7146" in alone and "0.2382" not in alone  # ours, not the paper's Table 3
    assert "(paper, ours/paper)" not in alone and "cells outside" not in alone


def test_markdown_document(bad_results, paper_results):
    text = reproduction_markdown(
        bad_results, CONFIG, command="hydftc reproduce configs/paper_tables.toml",
        config_path="configs/paper_tables.toml", version="0.1.0", date="2024-01-02",
        sensitivity={"controller period 1 ms": paper_results},
        sensitivity_overrides={"controller period 1 ms": {"simulation.controller_period": 1e-3}},
    )
    assert "Generated file" in text and "`hydftc reproduce configs/paper_tables.toml`" in text
    assert "hydftc 0.1.0 on 2024-01-02" in text
    assert "controller period: 0.0002 s" in text and "`pressure_rate`" in text
    for n in (3, 4, 5, 6):
        assert f"#### Table {n}." in text
    deviations_part = text.split("## Deviations")[1].split("## Sensitivity")[0]
    assert "- cell bc2 rmse faulty joint 2: ours 2.2014 deg vs paper 0.7338 deg" in deviations_part
    assert "- ordering failed: healthy mean joint 1: proposed = bc2 within 5%" in deviations_part
    assert "### controller period 1 ms" in text
    assert "`simulation.controller_period = 0.001`" in text


def test_markdown_without_deviations(paper_results):
    text = reproduction_markdown(paper_results, CONFIG, command="c", config_path="p",
                                 version="v")
    assert "None: every cell is within a factor 2" in text.split("## Deviations")[1]
    assert "## Sensitivity" not in text
