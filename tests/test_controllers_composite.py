"""The composite controller (beyond the paper), and the paper's three against reference data.

* Three-phase targets (`hydftc.analysis.targets`) met on a short scenario with two abrupt faults.
* Without a detection, composite is BC2 to the bit (s = 0: same law, same observer input; two
  code paths in one process).
* The paper's three give the trajectories of the committed reference data
  (`tests/data/paper_controllers.npz`: q, P1, P2, u and the estimates of a 0.4 s run each, every
  2 ms) within what round-off alone moves (`POSITION_TOLERANCE`, `RELATIVE_TOLERANCE`), so that
  another numpy, numba or machine passes and a change of the controllers or the plant does not.
  Regenerate the data only for an intended change: ``python tests/paper_reference.py``
  (`paper_reference`, which also holds the scenario).
"""

import numpy as np
import paper_reference
import pytest
from short_scenarios import PAPER_FIG, SHORT_FIG

from hydftc.analysis.metrics import run_metrics
from hydftc.analysis.targets import check_targets
from hydftc.results.record import FIELDS
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

# 4 s: observers settled by 1 s, step faults at 2 s (hip) and 3 s (knee), 0.5 s transient windows.
SHORT_STEP = {
    "simulation.duration": 4.0,
    "controller.detection_ignore_until": 1.0,
    "metrics.healthy_window": [1.0, 2.0],
    "metrics.faulty_window": [3.5, 4.0],
    "metrics.transient_window": 0.5,
    "faults": [{"actuator": "hip_cylinder", "profile": "step", "onset": 2.0, "final": 1.5e-9},
               {"actuator": "knee_cylinder", "profile": "step", "onset": 3.0, "final": 0.7e-9}],
}
# What round-off alone moves, from docs/convergence.md, "Yardstick: what round-off alone moves"
# (its ensemble: the table scenario with one input changed by 1e-15 to 4e-15 relative).
# q: "max abs(q - q_ref) over [0, horizon]" at 1 s, 5.58e-03 deg: 1 s is its shortest horizon
# that covers these 0.4 s runs (over 0.3 s round-off has not grown yet: 3.97e-08 deg).
POSITION_TOLERANCE = np.radians(5.58e-3)  # [rad]
# P1, P2, u and the estimates, which the yardstick does not measure directly: its "largest cell
# deviation of a member", 0.990 % (round-off's share of a value the study measures), of each
# column's largest |value| in the reference. The same ensemble on these runs moved q by at most
# 2.7e-10 rad and every other signal by at most 1.1e-8 of its range.
RELATIVE_TOLERANCE = 0.990e-2  # [-]
TIME_TOLERANCE = 1e-12  # [s] the record times are sample instants k * period, computed alike
@pytest.fixture(scope="module")
def step_runs():
    config = load_config(PAPER_FIG, SHORT_STEP)
    scenario = build_scenario(config)
    names = tuple(a.name for a in scenario.robot.valve_actuators)
    return {c: run_metrics(run_closed_loop(scenario, c).trace, config, names)
            for c in ("proposed", "bc2", "bca", "composite")}


def test_three_phase_targets_on_step_faults(step_runs):
    checks = check_targets(step_runs, "composite")
    assert len(checks) == 8 + 8 + 4
    failed = [f"{c.claim} {c.measured}" for c in checks if not c.passed]
    assert failed == []


def test_composite_detects_both_faults(step_runs):
    detections = step_runs["composite"].faults.detection
    assert [d.status for d in detections] == ["detected", "detected"]
    assert all(d.delay < 0.1 for d in detections)  # [s] a step of f3 C_t ~ 1e5 N/s >> rho


@pytest.fixture(scope="module")
def healthy_scenario():
    return build_scenario(load_config(PAPER_FIG, {**SHORT_FIG, "faults": []}))


def test_composite_is_bc2_without_detection(healthy_scenario):
    composite, bc2 = (run_closed_loop(healthy_scenario, c) for c in ("composite", "bc2"))
    assert np.all(composite.trace.switch == 0.0)
    np.testing.assert_array_equal(composite.trace.error, bc2.trace.error)
    np.testing.assert_array_equal(composite.trace.command, bc2.trace.command)


def largest_deviation(now, reference, names):
    """(deviation / tolerance, description) of the worst sample of any signal of a run.

    Args:
        now: `paper_reference.samples` of the fresh run.
        reference: The stored samples of the same controller.
        names: Column names per column kind: {"joint": (...), "actuator": (...)}.
    """
    worst = (-1.0, "no sample")
    for spec in FIELDS:
        if spec.name not in paper_reference.SIGNALS:
            continue
        new, old = now[spec.name], reference[spec.name]
        if new.shape != old.shape:
            return np.inf, f"{spec.symbol}: shape {new.shape}, reference {old.shape}"
        if spec.name == "position":
            tolerance = np.full(old.shape[1], POSITION_TOLERANCE)
        else:
            scale = np.max(np.abs(np.nan_to_num(old)), axis=0)  # (columns,), 0 if all NaN
            tolerance = RELATIVE_TOLERANCE * scale
        both_nan = np.isnan(new) & np.isnan(old)  # a controller without that estimate
        deviation = np.where(both_nan, 0.0, np.abs(new - old))  # NaN in one of them: NaN
        deviation = np.where(np.isnan(deviation), np.inf, deviation)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(deviation == 0.0, 0.0, deviation / tolerance)
        row, column = np.unravel_index(np.argmax(ratio), ratio.shape)
        if ratio[row, column] > worst[0]:
            worst = (float(ratio[row, column]), (
                f"{spec.symbol}[{names[spec.columns][column]}] at t = "
                f"{reference['time'][row]:.3f} s: {new[row, column]:.9g} {spec.unit}, reference "
                f"{old[row, column]:.9g} (|difference| {deviation[row, column]:.3g}, "
                f"tolerance {tolerance[column]:.3g})"))
    return worst


@pytest.fixture(scope="module")
def reference():
    return paper_reference.load()


@pytest.mark.parametrize("name", paper_reference.CONTROLLERS)
def test_paper_controllers_give_the_reference_trajectories(reference, name):
    run = paper_reference.run(name)
    now, stored = paper_reference.samples(run), reference[name]
    np.testing.assert_allclose(now["time"], stored["time"], rtol=0.0, atol=TIME_TOLERANCE)
    names = {"joint": run.joint_names, "actuator": run.actuator_names}
    ratio, where = largest_deviation(now, stored, names)
    assert ratio <= 1.0, (f"{name}: largest deviation from the reference data: {where}; "
                          f"reference made with {paper_reference.made_with()}")


def test_a_deviation_is_reported_with_its_signal_column_and_time(reference):
    stored = reference["bc2"]
    names = {"joint": ("hip_fe", "knee_fe"), "actuator": ("hip_cylinder", "knee_cylinder")}
    assert largest_deviation(stored, stored, names)[0] == 0.0
    moved = {**stored, "pressure_rod": stored["pressure_rod"].copy()}
    moved["pressure_rod"][57, 1] += 2e5  # [Pa] above 0.990 % of about 1.2e7 Pa
    ratio, where = largest_deviation(moved, stored, names)
    assert ratio > 1.0
    assert where.startswith(f"P2[knee_cylinder] at t = {stored['time'][57]:.3f} s: ")
    assert "|difference| 2e+05" in where
    lost = {**stored, "position": stored["position"].copy()}
    lost["position"][3, 0] = np.nan  # a NaN where the reference has a value
    ratio, where = largest_deviation(lost, stored, names)
    assert ratio == np.inf and where.startswith("q[hip_fe] at t = 0.006 s: nan rad, reference")
