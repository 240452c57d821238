"""The composite controller (beyond the paper) and the paper's three, unchanged to the bit.

* Three-phase targets (`hydftc.analysis.targets`) met on a short scenario with two abrupt faults.
* Without a detection, composite is BC2 to the bit (s = 0: same law, same observer input).
* The paper's three give the same trajectories, to the bit, as before composite was added
  (SHA-256 of the recorded error and command arrays; regenerate only for an intended change of
  the paper's controllers or of the plant).
"""

import hashlib

import numpy as np
import pytest
from short_scenarios import PAPER_FIG, SHORT_FIG

from hydftc.analysis.metrics import run_metrics
from hydftc.analysis.targets import check_targets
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
# SHA-256 (first 16 hex digits) of error + command bytes on SHORT_FIG, with the plant integration
# of the composite controller's time (RK4 at 50 us; the default since issue 15 is A56's). First
# measured before the composite controller existed (31a4e956..., 74f6fd83..., 42ef5f53...: the
# same code gave identical 30 s runs of configs/paper_fig.toml, and the controller-side spool
# model kept them); re-measured once when A96 computed three elementary functions in cheaper
# forms (the last bits of every run change), the composite code unchanged.
RK4_50US = {"simulation.integrator": "rk4", "simulation.plant_step": 5e-5}
PAPER_BITS = {
    "proposed": "1895a8379c17f203",
    "bc2": "5d9854fe810bd7d0",
    "bca": "f3f3f7d85d6a3d5c",
}


def digest(run) -> str:
    """First 16 hex digits of the SHA-256 of a run's error and command arrays."""
    data = run.trace.error.tobytes() + run.trace.command.tobytes()
    return hashlib.sha256(data).hexdigest()[:16]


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


@pytest.mark.parametrize("name", sorted(PAPER_BITS))
def test_paper_controllers_unchanged_to_the_bit(name):
    run = run_closed_loop(build_scenario(load_config(PAPER_FIG, {**SHORT_FIG, **RK4_50US})), name)
    assert digest(run) == PAPER_BITS[name]
