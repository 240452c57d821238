"""Divergence checks: what stops a run, and what the message says."""

import numpy as np
import pytest
from short_scenarios import PAPER_FIG

from hydftc.actuators import actuator_arrays
from hydftc.core.errors import SimulationError
from hydftc.plant import (
    STATUS_OK,
    build_plant,
    check_state,
    compile_plant,
    describe_failure,
    make_workspace,
)
from hydftc.plant.checks import STATUS_END_STOP, STATUS_NON_FINITE, STATUS_PRESSURE
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

TOL = 4e6  # pressure tolerance [Pa] (build_plant default)


@pytest.fixture(scope="module")
def leg_plant(leg, quiet_disturbances):
    return compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg),
                                     pressure_tolerance=TOL))


def healthy_state(leg):
    return np.array([-0.2, 1.4, 0.0, 0.0, 8e6, 7e6, 6e6, 5e6])


def names(leg):
    return tuple(a.name for a in leg.valve_actuators), leg.joint_names


def test_healthy_state_ok(leg, leg_plant):
    assert check_state(leg_plant, make_workspace(leg_plant), healthy_state(leg)) == (STATUS_OK, -1)


def test_nan_velocity(leg, leg_plant):
    x = healthy_state(leg)
    x[3] = np.nan  # velocity of the knee joint
    status, index = check_state(leg_plant, make_workspace(leg_plant), x)
    assert (status, index) == (STATUS_NON_FINITE, 3)
    message = describe_failure(leg_plant, status, index, 1.2345, x, *names(leg))
    assert message == (
        f"simulation diverged at t = 1.234500 s: joint velocity of joint '{leg.joint_names[1]}'"
        " = nan rad/s is not finite"
    )


def test_pressure_out_of_range(leg, leg_plant):
    x = healthy_state(leg)
    ps = leg_plant.actuators.supply_pressure[1]
    x[7] = ps + TOL + 1.0  # chamber 2 of the knee cylinder
    status, index = check_state(leg_plant, make_workspace(leg_plant), x)
    assert (status, index) == (STATUS_PRESSURE, 7)
    message = describe_failure(leg_plant, status, index, 0.5, x, *names(leg))
    knee = leg.valve_actuators[1].name
    assert f"chamber-2 pressure of actuator '{knee}'" in message
    assert "t = 0.500000 s" in message and "Pa is outside its physical range" in message
    # Just inside the tolerance is accepted; below the cavitation floor's band is not.
    x[7] = ps + TOL - 1.0
    assert check_state(leg_plant, make_workspace(leg_plant), x) == (STATUS_OK, -1)
    floor = leg_plant.vapour_pressure - leg_plant.cavitation_band
    x[4] = floor + 1.0
    assert check_state(leg_plant, make_workspace(leg_plant), x) == (STATUS_OK, -1)
    x[4] = floor - 1.0
    assert check_state(leg_plant, make_workspace(leg_plant), x) == (STATUS_PRESSURE, 4)


def test_negative_pressure_is_refused_whatever_the_tolerance(leg, leg_plant):
    """-0.25 MPa (a 4-DOF arm's start-up before cavitation): inside the old [Pr - tol, ...]."""
    x = healthy_state(leg)
    x[4] = -0.25e6
    assert check_state(leg_plant, make_workspace(leg_plant), x) == (STATUS_PRESSURE, 4)
    message = describe_failure(leg_plant, STATUS_PRESSURE, 4, 1.5, x, *names(leg))
    assert message.startswith(
        f"simulation stopped at t = 1.500000 s: chamber-1 pressure of actuator "
        f"'{leg.valve_actuators[0].name}' = -250000 Pa is outside its physical range "
        f"[p_v - band, Ps + tol] = [-98000, ")


def test_infinite_pressure_is_non_finite(leg, leg_plant):
    x = healthy_state(leg)
    x[5] = np.inf
    assert check_state(leg_plant, make_workspace(leg_plant), x) == (STATUS_NON_FINITE, 5)


def test_diverging_run_raises(paper_config_path):
    """A 10 ms plant step is far beyond RK4's stability limit of the hydraulic mode (the paper's
    config: no cavitation, A158, so the lower bound is Pr - tol)."""
    config = load_config(paper_config_path, {
        "simulation.duration": 0.5, "simulation.plant_step": 1e-2,
        "simulation.controller_period": 1e-2, "metrics.healthy_window": [0.1, 0.2],
        "metrics.faulty_window": [0.2, 0.5],
    })
    with pytest.raises(
        SimulationError,
        match=r"^proposed: simulation stopped at t = \d+\.\d{6} s: chamber-[12] pressure of "
              r"actuator '\w+' = .* Pa is outside its physical range \[Pr - tol, Ps \+ tol\]",
    ):
        run_closed_loop(build_scenario(config), "proposed")


def test_stroke_end_stops_the_run_only_when_asked(leg, leg_plant, quiet_disturbances):
    from test_actuators_end_stop import knee_beyond_extended_end

    stopping = compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg),
                                         pressure_tolerance=TOL, stop_at_limit=True))
    x = healthy_state(leg)
    assert check_state(stopping, make_workspace(stopping), x) == (STATUS_OK, -1)
    x[:2] = knee_beyond_extended_end(leg, 2e-4)
    assert check_state(leg_plant, make_workspace(leg_plant), x) == (STATUS_OK, -1)  # continue
    status, index = check_state(stopping, make_workspace(stopping), x)
    assert (status, index) == (STATUS_END_STOP, 1)
    message = describe_failure(stopping, status, index, 0.25, x, *names(leg))
    assert message.startswith(
        "simulation stopped at t = 0.250000 s: actuator 'knee_cylinder' hit its extended end "
        "stop: position 0.3612 m is 0.0002 m beyond the stroke end 0.361 m (stroke "
        "[0.281, 0.361] m)")
    assert message.endswith('set simulation.on_limit = "continue" to run on the end stop')
    x[1] = 1.4
    x[0] = leg.q_min[0] - 0.2  # the hip cylinder below its retracted end
    status, index = check_state(stopping, make_workspace(stopping), x)
    assert (status, index) == (STATUS_END_STOP, 0)
    assert "actuator 'hip_cylinder' hit its retracted end stop" in describe_failure(
        stopping, status, index, 0.25, x, *names(leg))


LIMIT_RUN = {  # a broken differentiator drives the knee onto its extended end stop at 1.35 s
    "controller.rate_differentiator.lipschitz": 1e30, "simulation.duration": 1.5,
    "metrics.healthy_window": [0.5, 1.0], "metrics.faulty_window": [1.0, 1.5],
}


def test_stroke_end_stops_the_run_with_a_diagnosis():
    config = load_config(PAPER_FIG, LIMIT_RUN)
    assert config["simulation"]["on_limit"] == "stop"  # the default
    with pytest.raises(
        SimulationError,
        match=r"^proposed: simulation stopped at t = 1\.34\d{4} s: actuator 'knee_cylinder' hit "
              r"its extended end stop: position 0\.361\d* m is [\d.e-]+ m beyond the stroke end "
              r"0\.361 m",
    ):
        run_closed_loop(build_scenario(config), "proposed")


def test_run_continues_on_the_end_stop_and_records_it():
    config = load_config(PAPER_FIG, {**LIMIT_RUN, "simulation.on_limit": "continue"})
    result = run_closed_loop(build_scenario(config), "proposed")
    (event,) = result.end_stops
    assert (event.actuator, event.end) == ("knee_cylinder", "extended")
    assert 1.34 <= event.time <= 1.35 and event.duration > 0.1  # rests on the stop to the end
    # held by the stop: well short of the 5.8 mm the knee went past its end without one, and
    # of the 0.8 mm at which the stop balances the whole force Ps A1
    assert 0.0 < event.penetration < 0.8e-3


def test_on_limit_choices_are_checked(paper_config_path):
    from hydftc.core.errors import ConfigError

    with pytest.raises(ConfigError, match=r"simulation\.on_limit.*'halt'.*stop.*continue"):
        load_config(paper_config_path, {"simulation.on_limit": "halt"})


def test_without_cavitation_the_lower_bound_is_return_pressure_less_tolerance(
    leg, quiet_disturbances
):
    """The paper's chambers (A158): no floor, A7's bound Pr - tol."""
    plant = compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg),
                                      pressure_tolerance=TOL, cavitation=False))
    x = healthy_state(leg)
    x[4] = plant.actuators.return_pressure[0] - TOL + 1.0
    assert check_state(plant, make_workspace(plant), x) == (STATUS_OK, -1)
    x[4] -= 2.0
    assert check_state(plant, make_workspace(plant), x) == (STATUS_PRESSURE, 4)
    message = describe_failure(plant, STATUS_PRESSURE, 4, 0.5, x, *names(leg))
    assert "outside its physical range [Pr - tol, Ps + tol] = [-3.7e+06, 2e+07] Pa" in message
