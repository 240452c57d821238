"""The Python loop's compiled half: what the law receives, when estimates are fetched."""

import numpy as np

from hydftc.controllers import Controller, ControllerRegistry, Estimates
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario
from hydftc.simulation.stepper import has_estimates

DURATION = 0.004  # [s] 20 samples
AT_REST = {"simulation.initial_velocity": "rest", "disturbances.external_force": [0.0, 0.0, 0.0],
           "disturbances.matched.amplitudes": [0.0, 0.0], "simulation.duration": DURATION,
           "metrics.healthy_window": [0.0, DURATION / 2],
           "metrics.faulty_window": [DURATION / 2, DURATION]}


class Scribbler(Controller):
    """Writes into the arrays it is given and keeps copies of what it saw."""

    def __init__(self, with_estimates):
        self.with_estimates = with_estimates
        self.reset()

    def reset(self):
        self.seen, self.calls = [], 0

    def step(self, t, q, p1, p2):
        self.seen.append(np.r_[q, p1, p2])
        q[:], p1[:], p2[:] = -1.0, -2.0, -3.0  # must change no record
        return np.zeros(2)


class Believer(Scribbler):
    def estimates(self):
        self.calls += 1
        k = float(len(self.seen))
        return Estimates(np.full(2, k), np.full(2, 2 * k), np.full(2, 3 * k), np.full(2, 4 * k))


def _run(controller, paper_config_path):
    registry = ControllerRegistry()
    registry.register("law", lambda context: controller)
    scenario = build_scenario(load_config(paper_config_path, AT_REST))
    return run_closed_loop(scenario, "law", backend="python", registry=registry)


def test_the_law_sees_the_measurements_and_its_writes_change_no_record(paper_config_path):
    law = Scribbler(False)
    run = _run(law, paper_config_path)
    assert not has_estimates(law) and len(law.seen) == round(DURATION / 2e-4)
    trace = run.trace  # one record row per 1 ms: sample 5 r
    for r in range(trace.time.shape[0]):
        seen = law.seen[5 * r]
        np.testing.assert_array_equal(seen[:2], trace.measured_position[r])
        np.testing.assert_array_equal(seen[2:4], trace.measured_pressure_cap[r])
        np.testing.assert_array_equal(seen[4:], trace.measured_pressure_rod[r])
    assert np.all(np.isnan(trace.mismatched_estimate)) and np.all(np.isnan(trace.switch))


def test_estimates_are_fetched_every_sample_from_a_law_that_has_them(paper_config_path):
    law = Believer(True)
    run = _run(law, paper_config_path)
    assert has_estimates(law) and law.calls == len(law.seen)
    k = 5 * np.arange(run.trace.time.shape[0]) + 1.0  # estimates after sample 5 r's step
    np.testing.assert_array_equal(run.trace.mismatched_estimate[:, 0], k)
    np.testing.assert_array_equal(run.trace.switch[:, 1], 4 * k)
