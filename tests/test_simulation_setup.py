"""Everything a run needs, built from a resolved configuration (`hydftc.simulation.setup`)."""

import copy

import numpy as np
import pytest

from hydftc.actuators.parameters import actuator_arrays
from hydftc.core.errors import ConfigError
from hydftc.faults import parse_faults
from hydftc.scenario.profiles import PROFILE_CODES
from hydftc.simulation.config import load_config
from hydftc.simulation.setup import (
    build_disturbances,
    build_reference,
    build_scenario,
    build_valves,
    initial_state,
    quiet,
)


@pytest.fixture(scope="module")
def config(paper_config_path):
    return load_config(paper_config_path)


#: Two joint names (a sinusoid does not look at them).
JOINTS = ("hip", "knee")


def changed(config, section, **values):
    out = copy.deepcopy(config)
    out[section].update(values)
    return out


def test_reference_is_the_sections_sinusoid(config):
    ref = build_reference(config, JOINTS)
    np.testing.assert_array_equal(ref.offset, [-0.2, 1.4])
    np.testing.assert_array_equal(ref.amplitude, [[0.5], [0.5]])
    np.testing.assert_allclose(ref.omega, [[4 * np.pi / 3]] * 2, rtol=1e-15)
    np.testing.assert_array_equal(ref.phase, [[0.0], [0.0]])
    assert ref.breaks.size == 0  # no polynomial
    with pytest.raises(ConfigError, match=r"^reference\.offset has 3 values; the robot has 2"):
        build_reference(changed(config, "reference", offset=[0.0, 0.1, 0.2]), JOINTS)


def test_disturbances_of_the_paper(config, leg):
    act = actuator_arrays(leg)
    dist = build_disturbances(config, leg, act, parse_faults(config["faults"]))
    np.testing.assert_array_equal(dist.force, [10.0, 0.0, -20.0])
    assert dist.force_kind == PROFILE_CODES["exponential"] and dist.force_rate == 1.0
    np.testing.assert_array_equal(dist.matched_amplitude, [[3.75e7, 1.25e7]] * 2)
    np.testing.assert_allclose(dist.matched_omega, [2 * np.pi / 3, 4 * np.pi / 3], rtol=1e-15)
    np.testing.assert_array_equal(dist.matched_to_p1, [1.0, 1.0])  # pressure_rate
    np.testing.assert_array_equal(dist.joint_viscous, leg.joint_damping)
    assert np.all(dist.actuator_viscous > 0.0)


def test_friction_switches_off(config, leg):
    off = changed(config, "disturbances", joint_friction=False, actuator_friction=False)
    dist = build_disturbances(off, leg, actuator_arrays(leg), ())
    for name in ("joint_viscous", "joint_coulomb", "actuator_viscous", "actuator_coulomb"):
        np.testing.assert_array_equal(getattr(dist, name), 0.0, err_msg=name)


def test_matched_amplitudes_and_periods_must_pair_up(config, leg):
    bad = copy.deepcopy(config)
    bad["disturbances"]["matched"]["periods"] = [3.0]
    with pytest.raises(ConfigError, match=r"^disturbances\.matched\.amplitudes has 2 values but "
                                          r"disturbances\.matched\.periods has 1; they must pair "
                                          r"up$"):
        build_disturbances(bad, leg, actuator_arrays(leg), ())


def test_quiet_switches_everything_off_and_keeps_the_layout(config, leg):
    dist = build_disturbances(config, leg, actuator_arrays(leg), parse_faults(config["faults"]))
    silent = quiet(dist)
    assert silent.force_kind == PROFILE_CODES["none"]
    for name, value in silent._asdict().items():
        if isinstance(value, np.ndarray):
            assert value.shape == getattr(dist, name).shape and not value.any(), name
    assert silent.joint_velocity_scale == dist.joint_velocity_scale
    for got, fault in zip(silent.faults, dist.faults, strict=True):
        assert np.shape(got) == np.shape(fault)


@pytest.mark.parametrize("velocity", ["reference", "rest"])
def test_initial_state_holds_gravity_on_the_reference(config, leg, velocity):
    config = changed(config, "simulation", initial_velocity=velocity)
    reference = build_reference(config, JOINTS)
    x0 = initial_state(config, leg, reference)
    q, v, p1, p2 = x0.reshape(4, 2)
    np.testing.assert_allclose(q, [-0.2, 1.4], rtol=1e-15)  # sin(0) = 0
    expected_v = (reference.amplitude * reference.omega)[:, 0] if velocity == "reference" else 0.0
    np.testing.assert_allclose(v, expected_v, rtol=1e-15)
    act = actuator_arrays(leg)
    np.testing.assert_array_equal(p2, 0.5 * (act.supply_pressure + act.return_pressure))
    assert np.all((act.return_pressure <= p1) & (p1 <= act.supply_pressure))
    force = act.area_cap * p1 - act.area_rod * p2  # [N]
    np.testing.assert_allclose(leg.valve_jacobian(q).T @ force, leg.gravity(q), rtol=1e-10)


def test_valves_from_the_valve_section(config):
    valves = build_valves(changed(config, "valve", model="second_order", natural_frequency=80.0,
                                  damping_ratio=[0.6, 0.7], deadband=0.0), 2)
    assert valves.second_order
    np.testing.assert_array_equal(valves.natural_frequency, [80.0, 80.0])
    np.testing.assert_array_equal(valves.damping_ratio, [0.6, 0.7])
    assert not build_valves(config, 2).second_order


def test_scenario_has_a_faulty_plant_and_a_quiet_nominal_model(config, leg):
    scenario = build_scenario(config, leg)
    assert scenario.robot is leg and scenario.config is config
    assert [f.onset for f in scenario.faults] == [40.0, 60.0]
    assert scenario.model.disturbances.force_kind == PROFILE_CODES["none"]
    assert not scenario.model.valve.second_order
    np.testing.assert_array_equal(scenario.initial_state,
                                  initial_state(config, leg, scenario.reference))
    spools = build_scenario(changed(config, "valve", model="second_order"), leg)
    assert spools.initial_state.shape == (12,) and not spools.initial_state[8:].any()


def test_supply_faults_need_the_supply_model(paper_config_path):
    from hydftc.simulation.setup import build_scenario

    config = load_config(paper_config_path, {"faults": [
        {"type": "pump_wear", "supply": "main", "onset": 1.0, "magnitude": 0.7}]})
    with pytest.raises(ConfigError, match=r"^faults of type pump_wear act on the supply model: "
                       r'set supply\.model = "pump"'):
        build_scenario(config)


def test_supply_model_appends_its_pressure_to_the_state(paper_config_path):
    from test_simulation_config import PUMP

    from hydftc.simulation.setup import build_scenario

    scenario = build_scenario(load_config(paper_config_path, PUMP))
    assert scenario.plant.supply.enabled
    x0 = scenario.initial_state
    assert x0.shape == (9,) and x0[-1] == 16e6  # nominal Ps at t = 0
    assert scenario.plant.supply.pump_flow == pytest.approx(2.5e-5, rel=1e-4)
    assert not scenario.model.supply.enabled  # the controller's model: the ideal supply
