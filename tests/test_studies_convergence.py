"""The convergence study's variants and figures (the 100 s study itself: docs/convergence.md)."""

import math

import numpy as np
import pytest

from hydftc.analysis.metrics import RunMetrics
from hydftc.simulation.config import load_config
from hydftc.studies.convergence import (
    BS3_TOLERANCES,
    CONVERGED_STEP,
    ENSEMBLE,
    RK4_STEPS,
    RunSummary,
    compare_variant,
    derivative_count,
    observed_orders,
    variant_config,
    variants,
    within_one_period,
)


def test_variants_cover_converged_ensemble_and_candidates(paper_config_path):
    config = load_config(paper_config_path)
    found = variants(config)
    kinds = [v.kind for v in found]
    assert kinds.count("converged") == 1
    assert kinds.count("ensemble") == len(ENSEMBLE) >= 8
    assert kinds.count("rk4") == len(RK4_STEPS) and kinds.count("bs3") == len(BS3_TOLERANCES)
    forces = {v.overrides["disturbances.external_force"][0] for v in found
              if v.kind == "ensemble"}
    assert len(forces) == len(ENSEMBLE) and 10.0 not in forces  # distinct doubles
    assert all(abs(f / 10.0 - 1.0) < 5e-15 for f in forces)
    rk4 = variant_config(str(paper_config_path), found[-len(BS3_TOLERANCES) - 1])
    assert rk4["simulation"]["plant_step"] == RK4_STEPS[-1]
    assert rk4["simulation"]["record_period"] == rk4["simulation"]["controller_period"]
    converged = variant_config(str(paper_config_path), found[0])
    assert (converged["simulation"]["integrator"], converged["simulation"]["plant_step"]) == (
        "rk4", CONVERGED_STEP)


def test_observed_order_and_cost():
    steps = (4e-5, 2e-5, 1e-5)
    errors = [3.0 * h**4 for h in steps]
    np.testing.assert_allclose(observed_orders(errors, steps), [4.0, 4.0], rtol=1e-12)
    assert observed_orders([0.0, 1.0], (2.0, 1.0)) == [None]
    rk4 = {"simulation": {"integrator": "rk4"}}
    bs3 = {"simulation": {"integrator": "bs3"}}
    assert derivative_count(rk4, 10, (40, 0)) == 160
    assert derivative_count(bs3, 10, (12, 2)) == 10 + 3 * 14


def _summary(controller, metrics, detection, position):
    return RunSummary("x", controller, metrics, detection, position, None, (1, 0), 4, 0.1)


def test_one_period_of_detection_difference_counts_despite_round_off():
    """Samples 300002 and 300001 at 0.2 ms are more than 2e-4 s apart in floating point."""
    late, early = 300002 * 2e-4, 300001 * 2e-4
    assert late - early > 2e-4
    assert within_one_period(late - early, 2e-4)
    assert not within_one_period(4e-4, 2e-4)
    assert not within_one_period(None, 2e-4)


def test_compare_variant_detection_and_trajectory():
    from hydftc.analysis.metrics import Detection, FaultFigures, WindowStats

    stats = (WindowStats(1.0, 0.5, 0.1, 0.6, 100), WindowStats(2.0, 1.0, 0.2, 1.1, 100))
    bigger = (WindowStats(1.01, 0.5, 0.1, 0.6, 100), WindowStats(2.0, 1.0, 0.2, 1.1, 100))
    empty = FaultFigures((Detection("a", None, None, None, False, "quiet"),), (None,), ())
    converged_pos = np.zeros((2001, 2))
    pos = converged_pos.copy()
    pos[10, 1] = 1e-6  # early (t = 10 ms)
    pos[1500, 0] = 1e-3  # late (t = 1.5 s)
    converged = [_summary("proposed", RunMetrics(stats, stats, empty), (40.1,), converged_pos)]
    runs = [_summary("proposed", RunMetrics(bigger, stats, empty), (40.1004,), pos)]
    figures = compare_variant(runs, converged, 2e-4)
    assert figures["cells"]["max_relative"] == pytest.approx(0.01)
    assert figures["cells"]["where"] == "proposed healthy max joint 1"
    assert figures["detection_difference"] == pytest.approx(4e-4)
    assert (figures["trajectory_max"], figures["trajectory_early_max"]) == (1e-3, 1e-6)
    missing = [_summary("proposed", RunMetrics(stats, stats, empty), (None,), converged_pos)]
    assert compare_variant(missing, converged, 2e-4)["detection_difference"] is None
    assert not math.isnan(figures["wall_time"])
