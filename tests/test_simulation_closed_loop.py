"""The oracle backend (Pinocchio plant, Python RK4) against the compiled closed loop."""

import numpy as np
import pytest

from hydftc.controllers import Controller
from hydftc.controllers.registry import ControllerRegistry
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import BACKENDS, run_closed_loop
from hydftc.simulation.setup import build_scenario

# [s] Pinocchio's Python path is slow (~1000 RK4 steps). Longer runs cannot agree to 1e-9:
# round-off differences between Pinocchio and the numba kernels (1e-16) are amplified by the
# closed loop (Levant's |sigma|^(2/3) is not Lipschitz at 0), measured on the position:
# 1e-14 at 0.05 s, 4e-13 at 0.1 s, 7e-12 at 0.2 s, 4e-10 at 0.3 s, 1.6e-6 at 0.5 s.
DURATION = 0.05
RTOL = 1e-9


@pytest.mark.parametrize("valves", [{}, {"valve.model": "second_order",
                                          "controller.valve_model": "lag"}])
def test_oracle_and_compiled_trajectories_agree(paper_config_path, valves):
    assert "oracle" in BACKENDS
    config = load_config(paper_config_path, {
        "simulation.duration": DURATION, "metrics.healthy_window": [0.0, DURATION / 2],
        "metrics.faulty_window": [DURATION / 2, DURATION], **valves,
    })
    scenario = build_scenario(config)
    compiled = run_closed_loop(scenario, "proposed", backend="compiled")
    oracle = run_closed_loop(scenario, "proposed", backend="oracle")
    assert (compiled.backend, oracle.backend) == ("compiled", "oracle")
    for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command"):
        a, b = getattr(compiled.trace, field), getattr(oracle.trace, field)
        np.testing.assert_allclose(b, a, rtol=RTOL, atol=RTOL * np.max(np.abs(a)), err_msg=field)
    np.testing.assert_allclose(oracle.trace.error, compiled.trace.error, rtol=RTOL, atol=1e-12)


# [s] The plant paths over one simulated second: the compiled closed loop's commands, played back
# open loop through the Pinocchio oracle plant, give the same trajectory (no controller to
# amplify round-off). ~20 s of Pinocchio calls from Python. Measured: 5e-16 relative at most.
PLAYBACK_DURATION = 1.0
PLAYBACK_RTOL = 1e-12


class Playback(Controller):
    """Replays recorded commands, one per sample (an open-loop 'controller')."""

    def __init__(self, commands):
        self.commands = commands
        self.reset()

    def reset(self):
        self.k = 0

    def step(self, t, q, p1, p2):
        self.k += 1
        return self.commands[self.k - 1].copy()


def test_oracle_plant_follows_the_compiled_run_for_one_second(paper_config_path):
    config = load_config(paper_config_path, {
        "simulation.duration": PLAYBACK_DURATION, "simulation.record_period": 2.0e-4,
        "metrics.healthy_window": [0.0, 0.5], "metrics.faulty_window": [0.5, 1.0],
    })
    scenario = build_scenario(config)
    compiled = run_closed_loop(scenario, "proposed", backend="compiled")
    assert compiled.trace.command.shape[0] == round(PLAYBACK_DURATION / 2.0e-4)
    registry = ControllerRegistry()
    registry.register("playback", lambda context: Playback(compiled.trace.command))
    oracle = run_closed_loop(scenario, "playback", backend="oracle", registry=registry)
    replayed = run_closed_loop(scenario, "playback", backend="python", registry=registry)
    assert (oracle.backend, replayed.backend) == ("oracle", "python")
    np.testing.assert_array_equal(oracle.trace.command, compiled.trace.command)
    for field in ("position", "velocity", "pressure_cap", "pressure_rod"):
        a, b = getattr(compiled.trace, field), getattr(oracle.trace, field)
        scale = np.max(np.abs(a))
        np.testing.assert_allclose(b, a, rtol=0, atol=PLAYBACK_RTOL * scale, err_msg=field)
        # the compiled plant replays its own closed loop exactly
        np.testing.assert_array_equal(getattr(replayed.trace, field), a, err_msg=field)


@pytest.mark.parametrize("robot, valve", [("planar3_twin", "valve2"),
                                          ("planar3_each", "cylinder2a")])
def test_the_three_backends_agree_on_twin_cylinders(paper_config_path, robot, valve):
    """Twin cylinders on a valve group (planar3_twin) or with a valve each (planar3_each):
    python, oracle and compiled loops."""
    from test_simulation import planar3_scenario

    scenario = planar3_scenario(paper_config_path, robot, valve)
    compiled = run_closed_loop(scenario, "proposed", backend="compiled")
    for backend in ("python", "oracle"):
        other = run_closed_loop(scenario, "proposed", backend=backend)
        for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command"):
            a, b = getattr(compiled.trace, field), getattr(other.trace, field)
            np.testing.assert_allclose(b, a, rtol=RTOL, atol=RTOL * np.max(np.abs(a)),
                                       err_msg=f"{backend} {field}")


#: Every kind of reference but the sinusoid, on the paper's leg (within its ranges and speeds).
REFERENCE_KINDS = {
    "multisine": {"kind": "multisine", "offset": [-0.2, 1.4], "terms": [
        {"joint": "hip_fe", "amplitude": 0.2, "period": 2.0},
        {"joint": "hip_fe", "amplitude": 0.05, "period": 0.37, "phase": 1.1},
        {"joint": "knee_fe", "amplitude": 0.3, "period": 1.3}]},
    "waypoints": {"kind": "waypoints", "waypoints": [
        {"time": 0.0, "position": [-0.2, 1.4]}, {"time": 1.5, "position": [0.1, 1.1]},
        {"time": 3.0, "position": [-0.3, 1.6]}]},
}


def _table(path):
    """The paper's motion at rest at t = 0 and 3 s (two periods of 1.5 s), every 10 ms."""
    t = np.arange(0.0, 3.0 + 5e-3, 0.01)  # (k,) [s]
    shape = 0.25 * (1.0 - np.cos(2.0 * np.pi * t / 1.5))  # [rad], 0 to 0.5
    np.savetxt(path, np.column_stack([t, -0.2 - shape, 1.0 + shape]), delimiter=",",
               header="time,hip_fe,knee_fe", comments="")
    return {"kind": "table", "file": str(path)}


@pytest.mark.parametrize("kind", [*sorted(REFERENCE_KINDS), "table"])
def test_every_reference_kind_is_tracked_in_the_compiled_loop(paper_config_path, tmp_path,
                                                               kind):
    from hydftc.scenario.reference import sampled

    reference = _table(tmp_path / "ref.csv") if kind == "table" else REFERENCE_KINDS[kind]
    config = load_config(paper_config_path, {
        "simulation.duration": 3.0, "faults": [], "reference": reference,
        "metrics.healthy_window": [0.0, 1.5], "metrics.faulty_window": [1.5, 3.0],
    })
    scenario = build_scenario(config)
    run = run_closed_loop(scenario, "proposed", backend="compiled")
    trace = run.trace
    np.testing.assert_array_equal(trace.desired, sampled(scenario.reference, trace.time)[0])
    # the paper's healthy maxima are 0.06 and 0.36 deg on a faster sinusoid (Table 3): a
    # reference the law follows stays within 1 deg once the start-up transient is over
    late = trace.error_time >= 0.5
    assert np.degrees(np.abs(trace.error[late])).max() < 1.0
