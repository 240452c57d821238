"""The backstepping law (28)-(32) on cases with a known answer."""

import numpy as np
import pytest
from short_scenarios import PAPER_FIG, SHORT_FIG

from hydftc.controllers.backstepping import virtual_force
from hydftc.controllers.base import ControllerContext
from hydftc.controllers.builtin import VARIANTS, BacksteppingController
from hydftc.controllers.names import BC2, BUILTIN_CONTROLLERS
from hydftc.controllers.registry import registry
from hydftc.plant import compile_plant
from hydftc.plant.dynamics import plant_kinematics
from hydftc.simulation.config import load_config
from hydftc.simulation.setup import build_scenario

TIMES = (0.0, 0.37, 1.2)  # [s] sample times of the checks
RTOL = 1e-9  # the compiled model against Pinocchio: round-off only


@pytest.fixture(scope="module")
def controller():
    scenario = build_scenario(load_config(PAPER_FIG, SHORT_FIG))
    sim = scenario.config["simulation"]
    context = ControllerContext(scenario.robot, compile_plant(scenario.model),
                                scenario.reference, sim["controller_period"],
                                scenario.config["controller"])
    return scenario, BacksteppingController(context, BC2)


def reference(ref, t):
    """q_d, its rate and acceleration at t [s] (rad, rad/s, rad/s^2): the paper's sinusoid."""
    amplitude, omega, phase = ref.amplitude[:, 0], ref.omega[:, 0], ref.phase[:, 0]  # one term
    angle = omega * t + phase
    return (ref.offset + amplitude * np.sin(angle),
            amplitude * omega * np.cos(angle),
            -amplitude * omega**2 * np.sin(angle))


@pytest.mark.parametrize("t", TIMES)
def test_on_the_reference_the_virtual_force_is_the_inverse_dynamics(controller, t):
    """Zero error, zero disturbance estimate: alpha2 (30) = J_v^-T (M q_d'' + C q_d' + G).

    With z1 = z2 = 0 and x4_hat = 0, eq. (28)-(30) leave alpha1 = q_d', d(alpha1)/dt = q_d'' and
    alpha2 the cylinder forces whose torque is the nominal model's inverse dynamics along the
    reference, here computed by Pinocchio from the robot's own model.
    """
    scenario, law = controller
    robot, params, state, work = scenario.robot, law.params, law.state, law.work
    qd, qd_dot, qd_ddot = reference(scenario.reference, t)
    state.rate[1, :] = qd_dot  # the rate differentiator's estimate x2_bar
    state.mismatched[:, 2] = 0.0  # x4_hat
    q = np.ascontiguousarray(qd)
    plant_kinematics(params.model, work.plant, q, state.rate[1].copy())
    virtual_force(params, state, work, t, q)
    torque = (robot.mass_matrix(qd) @ qd_ddot + robot.coriolis(qd, qd_dot)
              + robot.gravity(qd))  # (n,) [N m]
    expected = np.linalg.solve(robot.valve_jacobian(qd).T, torque)  # (n_v,) [N]
    np.testing.assert_allclose(work.z2, 0.0, atol=1e-12)
    np.testing.assert_allclose(work.alpha2, expected, rtol=RTOL)


def test_every_builtin_controller_is_a_declared_variant():
    """The registry's built-ins are the variants of one law, each named once."""
    assert tuple(VARIANTS) == BUILTIN_CONTROLLERS
    assert set(BUILTIN_CONTROLLERS) <= set(registry.names())
    assert len({v.switch for v in VARIANTS.values()}) == len(VARIANTS)
    assert [v.name for v in VARIANTS.values() if v.paper] == ["proposed", "bc2", "bca"]
