"""Three-phase targets of a controller beyond the paper (synthetic metrics)."""

import pytest

from hydftc.analysis.metrics import FaultFigures, RunMetrics, TransientPeak, WindowStats
from hydftc.analysis.targets import HEALTHY_TOLERANCE, check_targets


def metrics(healthy, faulty, peaks):
    """RunMetrics with every metric of a window equal to one value per joint."""
    def window(values):
        return tuple(WindowStats(v, v, v, v, 10) for v in values)

    faults = FaultFigures((), (), (TransientPeak("hip", 15.0, tuple(peaks)),))
    return RunMetrics(window(healthy), window(faulty), faults)


@pytest.fixture
def paper():
    return {
        "proposed": metrics([0.10, 0.30], [0.20, 0.40], [1.2, 4.0]),
        "bc2": metrics([0.10, 0.30], [0.90, 1.30], [0.9, 1.3]),
        "bca": metrics([0.20, 0.40], [0.19, 0.41], [1.1, 3.9]),
    }


def test_all_targets_met(paper):
    results = {**paper, "new": metrics([0.10, 0.30], [0.05, 0.30], [0.3, 0.7])}
    checks = check_targets(results, "new")
    assert len(checks) == 4 * 2 + 4 * 2 + 2
    assert all(c.passed for c in checks)


def test_each_phase_can_fail(paper):
    slack = 1.0 + 2 * HEALTHY_TOLERANCE
    results = {**paper, "new": metrics([0.10, 0.30 * slack], [0.19, 0.45], [0.3, 1.4])}
    failed = [c.claim for c in check_targets(results, "new") if not c.passed]
    assert any(c.startswith("T1 healthy max joint 2") for c in failed)
    assert any(c.startswith("T2 faulty rmse joint 2") for c in failed)
    assert not any(c.startswith("T2 faulty max joint 1") for c in failed)  # equal: at least as good
    assert [c for c in failed if c.startswith("T3")] == [
        "T3 transient peak after hip onset (15 s) joint 2: new <= bc2"]


def test_missing_controller(paper):
    with pytest.raises(KeyError, match="need new"):
        check_targets(paper, "new")
