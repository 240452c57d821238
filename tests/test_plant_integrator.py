"""Fixed-step RK4: energy conservation of the passive mechanics and fourth-order convergence."""

import numpy as np
import pinocchio as pin
import pytest

from hydftc.actuators import actuator_arrays
from hydftc.config import load_config
from hydftc.plant import advance, build_plant, compile_plant, make_workspace, rk4_step
from hydftc.simulation import build_scenario

DURATION = 1.5  # [s] passive swing
CHUNK = 0.01  # [s] energy sampled every chunk


def passive_energy_drift(robot, quiet_disturbances, h):
    """Max |E(t) - E(0)| / max KE along a frictionless swing with zero actuator force."""
    n = robot.n
    act = actuator_arrays(robot)
    # Zero piston areas and no end stops (the swing passes the stroke ends): the actuators
    # exert no force; all disturbances off.
    act = act._replace(area_cap=np.zeros(n), area_rod=np.zeros(n),
                       end_stop_stiffness=np.zeros(n), end_stop_damping=np.zeros(n))
    params = compile_plant(build_plant(robot, act, quiet_disturbances(robot)))
    work = make_workspace(params)
    data = robot.model.createData()

    def energies(x):
        q, v = x[:n], x[n : 2 * n]
        kinetic = 0.5 * v @ robot.mass_matrix(q) @ v
        return kinetic, kinetic + pin.computePotentialEnergy(robot.model, data, q)

    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    q0 = 0.5 * (lo + hi) + 0.2 * (hi - lo)  # off equilibrium, at rest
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


@pytest.mark.parametrize("name", ["leg", "planar3"])
def test_passive_energy_conserved_fourth_order(request, quiet_disturbances, name):
    robot = request.getfixturevalue(name)
    coarse = passive_energy_drift(robot, quiet_disturbances, 1e-3)
    fine = passive_energy_drift(robot, quiet_disturbances, 5e-4)
    print(f"{name}: energy drift / max KE: h=1ms {coarse:.2e}, h=0.5ms {fine:.2e}, "
          f"ratio {coarse / fine:.1f}")
    assert coarse < 2e-8  # measured 2.4e-9 (leg), 1.1e-8 (planar3)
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
