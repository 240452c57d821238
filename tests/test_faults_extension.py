"""A fault type declared here, outside hydftc, runs in the compiled loop like a built-in one."""

import numpy as np
import pytest

from hydftc.core.schema import Field
from hydftc.faults import Effect, FaultType, fault_types, supplies
from hydftc.results.run_result import RunResult
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

ONSET = 0.3  # [s]
SHORT = {"simulation.duration": 0.6, "metrics.healthy_window": [0.1, 0.3],
         "metrics.faulty_window": [0.3, 0.6], "controller.detection_ignore_until": 0.05}


def _supply_sag(fault, robot):
    """The supply falls by a fraction of its nominal pressure, on every actuator it feeds."""
    rows = supplies(robot)[fault.parameters["supply"]]
    return tuple(Effect("supply_drop", i,
                        fault.magnitude * robot.valve_actuators[i].supply_pressure)
                 for i in rows)


SUPPLY_SAG = FaultType(
    "supply_sag", "sagging supply: it falls by a fraction of its nominal pressure",
    Field("float", None, "- (fraction of P_s)", 0.0, 0.5), {"supply": Field("str", "main")},
    _supply_sag, lambda entry: f"supply {entry['supply']}",
    unit="Pa",  # its value is the supply drop its effects apply, not the fraction it is given in
)


@pytest.fixture
def supply_sag():
    fault_types.register(SUPPLY_SAG)
    yield SUPPLY_SAG
    fault_types.unregister("supply_sag")


def _run(paper_config_path, faults, duration=0.6):
    config = load_config(paper_config_path, {**SHORT, "simulation.duration": duration,
                                             "faults": faults})
    return run_closed_loop(build_scenario(config), "proposed")


def test_toy_fault_type_runs_in_the_compiled_loop(paper_config_path, supply_sag):
    worn = _run(paper_config_path, [{"type": "supply_sag", "onset": ONSET, "magnitude": 0.25,
                                     "profile": "step"}])
    healthy = _run(paper_config_path, [])
    assert worn.backend == "compiled"
    t = worn.trace.time
    before, after = t < ONSET, t > ONSET + 0.01
    # the fault's true value is recorded, in its channel's unit [Pa]
    np.testing.assert_array_equal(worn.trace.fault_value[before, 0], 0.0)
    np.testing.assert_allclose(worn.trace.fault_value[after, 0], 0.25 * 16e6, rtol=1e-15)
    columns = RunResult.from_output(worn).to_pandas().columns
    assert "fault[faults[0] supply_sag supply main] [Pa]" in columns
    # nothing changes before the onset (to the bit), the pressures do after it
    worn_p, healthy_p = worn.trace.pressure_cap, healthy.trace.pressure_cap
    np.testing.assert_array_equal(worn_p[before], healthy_p[before])
    assert np.max(np.abs(worn_p[after] - healthy_p[after])) > 1e4


def test_toy_type_is_validated_like_a_builtin(paper_config_path, supply_sag):
    with pytest.raises(ValueError, match=r"faults\[0\]\.magnitude = 0\.9 - \(fraction of P_s\) "
                       r"is out of range; allowed \[0, 0\.5\]"):
        _run(paper_config_path, [{"type": "supply_sag", "onset": ONSET, "magnitude": 0.9}])


def test_position_sensor_bias_moves_the_true_position(paper_config_path):
    """The controller tracks the biased measurement, so the true knee error shifts by ~ -bias.

    Only approximately: the closed loop is nonlinear (friction, the observers' response to the
    step of the measurement), so the shift against the healthy run is -bias within 30 %.
    """
    bias = 0.01  # [rad]
    run = _run(paper_config_path, [{"type": "position_sensor", "joint": "knee_fe",
                                    "magnitude": bias, "profile": "step", "onset": ONSET}], 2.0)
    late = run.trace.error_time > ONSET + 1.0  # after the observers' transient
    healthy = _run(paper_config_path, [], 2.0)
    shift = run.trace.error[late, 1] - healthy.trace.error[late, 1]
    assert np.mean(shift) == pytest.approx(-bias, abs=0.3 * bias)
    hip = run.trace.error[late, 0] - healthy.trace.error[late, 0]  # through the coupling only
    assert np.mean(np.abs(hip)) < 0.3 * bias
