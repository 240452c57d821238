"""Whether the hydraulics can follow a reference (`hydftc.scenario.feasibility`)."""

from types import SimpleNamespace

import numpy as np
import pytest

from hydftc.actuators.parameters import actuator_arrays
from hydftc.core.errors import ConfigError
from hydftc.model.robot import load_robot
from hydftc.scenario.feasibility import (
    check_feasible,
    check_valves_and_conditioning,
    valve_speed_limits,
    velocity_limits,
)
from hydftc.scenario.reference import sinusoid

T = np.arange(0.0, 2.0, 1e-3)  # [s]


@pytest.fixture(scope="module")
def leg():
    return load_robot("hyq_leg")


def _knee_sinusoid(amplitude, period):
    return sinusoid(np.array([-0.2, 1.4]), np.array([0.0, amplitude]),
                    np.array([1.0, 2 * np.pi / period]), np.zeros(2))


def test_the_valve_speed_is_the_full_opening_flow_over_the_inflow_area(leg):
    act = actuator_arrays(leg)
    extend, retract = valve_speed_limits(act)
    flow = act.valve_gain * act.u_max * np.sqrt(act.supply_pressure - act.return_pressure)
    np.testing.assert_allclose(extend, flow / act.area_cap, rtol=1e-15)
    np.testing.assert_allclose(retract * act.area_rod, act.valve_gain * np.abs(act.u_min)
                               * np.sqrt(act.supply_pressure - act.return_pressure), rtol=1e-15)
    np.testing.assert_array_equal(velocity_limits(leg), [12.0, 12.0])  # hyq_leg.urdf


def test_the_paper_reference_is_feasible(leg):
    check_feasible(_knee_sinusoid(0.5, 1.5), leg, actuator_arrays(leg), T, "x.toml: ")


def test_a_joint_faster_than_its_urdf_limit_is_named(leg):
    # 0.5 rad at 0.2 s: 15.7 rad/s at t = 0 > 12 rad/s
    with pytest.raises(ConfigError, match=r"^x\.toml: reference of joint 'knee_fe' moves at "
                                          r"15\.71 rad/s at t = 0 s; its velocity limit is 12 "
                                          r"rad/s \(hyq_leg\.urdf <limit velocity>\)$"):
        check_feasible(_knee_sinusoid(0.5, 0.2), leg, actuator_arrays(leg), T, "x.toml: ")


def test_a_reference_faster_than_the_valve_is_named_with_its_limit(leg):
    # 0.5 rad at 0.4 s: 7.85 rad/s, within 12 rad/s, but the knee cylinder's valve gives
    # at most 0.33 m/s extending: the joint speed times its lever of about 0.045 m/rad
    act = actuator_arrays(leg)
    extend, retract = valve_speed_limits(act)
    with pytest.raises(ConfigError, match=r"^x\.toml: reference of joint 'knee_fe' needs \S+ "
                                          r"(extending|retracting) at 0\.3\d+ m/s at t = \S+ s; "
                                          r"its valve delivers at most (0\.3299|0\.5414) m/s"):
        check_feasible(_knee_sinusoid(0.5, 0.4), leg, act, T, "x.toml: ")
    assert extend[1] == pytest.approx(0.3299, abs=1e-4) and retract[1] < 0.55


def test_a_near_singular_pose_along_the_reference_is_named():
    def jacobian(q):  # rank lost as q[1] -> 1: the second column tends to the first
        return np.array([[1.0, 1.0], [1.0, q[1]]])

    robot = SimpleNamespace(valve_jacobian=lambda q: np.eye(2), all_actuator_jacobian=jacobian,
                            valve_actuators=(), joint_names=("a", "b"))
    act = SimpleNamespace(supply_pressure=np.ones(0), return_pressure=np.zeros(0),
                          valve_gain=np.ones(0), u_max=np.ones(0), u_min=-np.ones(0),
                          area_cap=np.ones(0), area_rod=np.ones(0))
    t = np.array([0.0, 1.0, 2.0])
    q = np.array([[0.0, 0.0], [0.0, 0.5], [0.0, 1.0 + 1e-5]])
    with pytest.raises(ConfigError, match=r"^x\.toml: reference of joint '[ab]' reaches a "
                                          r"near-singular pose at t = 2 s \(q = \[0\.0, 1\.0\]\): "
                                          r"inverse condition number \S+ of the row-normalised "
                                          r"J_a, allowed >= 0\.001$"):
        check_valves_and_conditioning(robot, act, t, q, np.zeros((3, 2)), "x.toml: ")
