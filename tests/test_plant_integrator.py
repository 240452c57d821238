"""RK4: energy conservation and fourth order; BS3: third order, error control, the plant."""

from typing import NamedTuple

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import expm

from hydftc.actuators import actuator_arrays, cylinder_arrays
from hydftc.compiler.jit import per_sample
from hydftc.plant import (
    StepControl,
    advance,
    build_plant,
    compile_plant,
    make_workspace,
    rk4_step,
)
from hydftc.plant.checks import STATUS_STEP_SIZE, describe_failure
from hydftc.plant.integrator import ACCEPTED, BS3, REJECTED, STEP_FAILED, make_bs3_sample
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

DURATION = 1.5  # [s] passive swing
CHUNK = 0.01  # [s] energy sampled every chunk
CONTINUOUS_START = 0.4  # [rad] planar3_machine's j1 start (range [-1, 1]), here plus one turn


def passive_energy_drift(robot, quiet_disturbances, h):
    """Max |E(t) - E(0)| / max KE along a frictionless swing with zero actuator force."""
    n, n_a = robot.n, len(robot.all_actuators)
    # Zero piston areas and no end stops (the swing passes the stroke ends): the actuators
    # exert no force; all disturbances off.
    cylinders = cylinder_arrays(robot)._replace(
        area_cap=np.zeros(n_a), area_rod=np.zeros(n_a), end_stop_stiffness=np.zeros(n_a),
        end_stop_damping=np.zeros(n_a))
    params = compile_plant(build_plant(robot, actuator_arrays(robot), quiet_disturbances(robot),
                                       cylinders=cylinders))
    work = make_workspace(params)
    data = robot.model.createData()

    def energies(x):
        q, v = x[:n], x[n : 2 * n]
        kinetic = 0.5 * v @ robot.mass_matrix(q) @ v
        potential = pin.computePotentialEnergy(robot.model, data, robot.configuration(q))
        return kinetic, kinetic + potential

    lo, hi = robot.range_min, robot.range_max  # the joint limits on a bounded joint
    # off equilibrium, at rest; a continuous joint one turn past planar3_machine's revolute j1
    q0 = np.where(robot.continuous, 2.0 * np.pi + CONTINUOUS_START,
                  0.5 * (lo + hi) + 0.2 * (hi - lo))
    x = np.concatenate([q0, np.zeros(n), np.full(n, 5e6), np.full(n, 5e6)])
    _, e0 = energies(x)
    steps = round(CHUNK / h)
    drift, kinetic_max = 0.0, 0.0
    u = np.zeros(n)
    for k in range(round(DURATION / CHUNK)):
        advance(params, work, k * CHUNK, x, u, h, steps)
        kinetic, total = energies(x)
        drift = max(drift, abs(total - e0))
        kinetic_max = max(kinetic_max, kinetic)
    assert kinetic_max > 1.0  # [J] it really swings
    return drift / kinetic_max


@pytest.mark.parametrize("name", ["leg", "planar3", "planar3_continuous", "planar3_twin",
                                  "planar3_each"])
def test_passive_energy_conserved_fourth_order(request, quiet_disturbances, name):
    robot = request.getfixturevalue(name)
    coarse = passive_energy_drift(robot, quiet_disturbances, 1e-3)
    fine = passive_energy_drift(robot, quiet_disturbances, 5e-4)
    print(f"{name}: energy drift / max KE: h=1ms {coarse:.2e}, h=0.5ms {fine:.2e}, "
          f"ratio {coarse / fine:.1f}")
    assert coarse < 2e-8  # measured 2.4e-9 (leg), 1.1e-8 (planar3 and planar3_continuous)
    assert 12.0 < coarse / fine < 20.0  # h^4: 16


@pytest.fixture(scope="module")
def paper_scenario(paper_config_path):
    return build_scenario(load_config(paper_config_path))


def test_rk4_order_on_hydraulic_plant(paper_scenario):
    """Self-convergence of the full plant (friction, load, matched disturbance) under fixed u."""
    sc = paper_scenario
    u = np.array([0.8, -0.5])  # [V]

    plant = compile_plant(sc.plant)

    def final_state(h, duration=0.02):  # open loop: the leg falls; keep it short
        x = sc.initial_state.copy()
        advance(plant, make_workspace(plant), 0.0, x, u, h, round(duration / h))
        return x

    reference = final_state(3.125e-6)
    scale = np.abs(reference) + 1.0
    errors = [np.max(np.abs(final_state(h) - reference) / scale) for h in (1e-4, 5e-5, 2.5e-5)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    print(f"RK4 errors {errors}, ratios {ratios}")
    assert errors[1] < 1e-8  # at the paper config's 50 us step
    assert all(12.0 < r < 20.0 for r in ratios)


def test_advance_equals_repeated_steps(paper_scenario):
    sc = paper_scenario
    u = np.array([1.0, 2.0])
    x_a = sc.initial_state.copy()
    x_b = sc.initial_state.copy()
    plant = compile_plant(sc.plant)
    work = make_workspace(plant)
    advance(plant, work, 0.3, x_a, u, 5e-5, 4)
    for k in range(4):
        rk4_step(plant, work, 0.3 + k * 5e-5, x_b, u, 5e-5)
    np.testing.assert_array_equal(x_a, x_b)


# ------------------------------------------------------------------ error-controlled BS3
class LinearWork(NamedTuple):
    """The fields of `PlantWorkspace` that the BS3 integrator uses, for an m-state ODE."""

    slopes: np.ndarray  # (4, m)
    stage: np.ndarray  # (m,)
    step_state: np.ndarray  # (5,)
    error_scale: np.ndarray  # (m,)


def linear_work(m: int) -> LinearWork:
    return LinearWork(np.zeros((4, m)), np.zeros(m), np.zeros(5), np.ones(m))


@per_sample
def linear_derivative(a, work, t, x, u, out):
    """dx/dt = A x + u (A: (m, m), u: (m,) held)."""
    for i in range(x.shape[0]):
        out[i] = u[i]
        for j in range(x.shape[0]):
            out[i] += a[i, j] * x[j]


linear_sample = make_bs3_sample(linear_derivative)
# Damped oscillator (eigenvalues -0.5 +- 3i) and a decaying mode (-2): a closed form by expm.
LINEAR_A = np.array([[0.0, 1.0, 0.0], [-9.25, -1.0, 0.0], [0.0, 0.0, -2.0]])
LINEAR_X0 = np.array([1.0, 0.0, 1.0])
LINEAR_U = np.zeros(3)
LINEAR_T = 2.0  # [s]


def linear_run(period: float, rtol: float, atol: float) -> tuple[np.ndarray, np.ndarray]:
    """BS3 over LINEAR_T in samples of `period` [s]: (final state, step state)."""
    control = StepControl(BS3, period, period, 1, rtol, atol)
    work, x = linear_work(3), LINEAR_X0.copy()
    for k in range(round(LINEAR_T / period)):
        linear_sample(LINEAR_A, work, control, k * period, x, LINEAR_U)
    return x, work.step_state


def test_bs3_is_third_order_on_a_linear_ode():
    """Tolerances so loose that every sample is one accepted step of h = period."""
    exact = expm(LINEAR_A * LINEAR_T) @ LINEAR_X0
    errors = []
    for period in (0.04, 0.02, 0.01):
        x, state = linear_run(period, 0.1, 0.1)
        assert (state[ACCEPTED], state[REJECTED]) == (round(LINEAR_T / period), 0)
        errors.append(np.max(np.abs(x - exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(f"BS3 errors {errors}, observed orders {orders}")
    np.testing.assert_allclose(orders, 3.0, atol=0.1)


def test_bs3_error_control_meets_its_tolerance():
    """Inside 0.1 s samples the controller chooses the steps; the error follows the tolerance."""
    exact = expm(LINEAR_A * LINEAR_T) @ LINEAR_X0
    errors, steps = [], []
    for tol in (1e-4, 1e-6, 1e-8):
        x, state = linear_run(0.1, tol, tol)
        errors.append(np.max(np.abs(x - exact)))
        steps.append(state[ACCEPTED])
    print(f"BS3 tolerances 1e-4, 1e-6, 1e-8: errors {errors}, steps {steps}")
    assert all(e < 20.0 * tol for e, tol in zip(errors, (1e-4, 1e-6, 1e-8), strict=True))
    assert errors[0] > errors[1] > errors[2]
    assert steps[0] < steps[1] < steps[2]  # ~ tol^(-1/3): more steps for less error


def short_closed_loop(paper_config_path, **simulation):
    """50 ms of the paper's closed loop (the compiled loop the other tests compile too)."""
    config = load_config(paper_config_path, {
        "simulation.duration": 0.05, "metrics.healthy_window": [0.0, 0.025],
        "metrics.faulty_window": [0.025, 0.05],
        **{f"simulation.{key}": value for key, value in simulation.items()}})
    return run_closed_loop(build_scenario(config), "proposed")


def test_bs3_plant_against_fine_rk4(paper_config_path):
    """The closed loop's plant by BS3 against RK4 at 5 us (converged: RK4 tests above)."""
    fine = short_closed_loop(paper_config_path, plant_step=5e-6)
    truth = np.hstack([fine.trace.position, fine.trace.pressure_cap, fine.trace.pressure_rod])
    scale = np.abs(truth).max(axis=0)  # (3n,) [rad, Pa, Pa]
    errors, steps = {}, {}
    for tol in (1e-4, 1e-6, 1e-8):
        run = short_closed_loop(paper_config_path, integrator="bs3", rtol=tol, atol=tol)
        state = np.hstack([run.trace.position, run.trace.pressure_cap, run.trace.pressure_rod])
        errors[tol] = np.max(np.abs(state - truth) / scale)
        steps[tol] = run.plant_steps
        print(f"BS3 tol {tol:g}: error {errors[tol]:.2e}, (accepted, rejected) {steps[tol]}")
    assert fine.plant_steps == (250 * 40, 0)
    assert errors[1e-8] < 1e-7
    assert errors[1e-8] < errors[1e-6] < errors[1e-4] < 1e-2
    assert steps[1e-4][0] < steps[1e-6][0] < steps[1e-8][0]
    assert steps[1e-4][0] >= 250  # at least one step per sample


def test_bs3_step_failure_is_flagged_and_described(paper_scenario):
    """A derivative that is never finite: the step shrinks to its minimum and the run stops."""
    control = StepControl(BS3, 0.1, 0.1, 1, 1e-6, 1e-6)
    work, x = linear_work(3), LINEAR_X0.copy()
    linear_sample(np.full((3, 3), np.nan), work, control, 0.0, x, LINEAR_U)
    assert work.step_state[STEP_FAILED] == 1.0
    assert work.step_state[REJECTED] == 15  # 0.2^15 = 3.3e-11: the first step below 1e-10 T
    np.testing.assert_array_equal(x, LINEAR_X0)  # no step accepted
    sc = paper_scenario
    message = describe_failure(sc.plant, STATUS_STEP_SIZE, 4, 0.5, sc.initial_state,
                               ("hip_cylinder", "knee_cylinder"), ("hip_fe", "knee_fe"))
    assert message.startswith("simulation stopped at t = 0.500000 s: the bs3 integrator's step "
                              "fell below its minimum")
    assert "chamber-1 pressure of actuator 'hip_cylinder'" in message
