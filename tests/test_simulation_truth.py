"""The true lumped disturbances x4, x5 (`hydftc.simulation.truth`) on known answers."""

import numpy as np
import pytest

from hydftc.actuators.parameters import actuator_arrays
from hydftc.plant import compile_plant
from hydftc.plant.build import build_plant
from hydftc.plant.parameters import make_workspace
from hydftc.simulation.truth import lumped_disturbances

STATES = 5  # random states per case
ATOL_X4 = 1e-9  # [rad/s^2]: round-off of M^-1 tau on the leg
ATOL_X5 = 1.0  # [N/s]: round-off of a difference of force rates of about 1e7 N/s


@pytest.fixture(scope="module")
def leg_plants(leg, quiet_disturbances):
    """Factory: (true plant, nominal model) of the leg, the plant with `changes` disturbances."""
    arrays = actuator_arrays(leg)
    model = compile_plant(build_plant(leg, arrays, quiet_disturbances(leg)))

    def make(**changes):
        return compile_plant(build_plant(leg, arrays, quiet_disturbances(leg, **changes))), model

    return make


def random_states(leg, rng):
    arrays = actuator_arrays(leg)
    for _ in range(STATES):
        q = rng.uniform(np.asarray(leg.range_min) + 0.1, np.asarray(leg.range_max) - 0.1)
        v = rng.normal(0.0, 1.0, 2)
        p1 = rng.uniform(arrays.return_pressure + 1e6, arrays.supply_pressure - 1e6)
        p2 = rng.uniform(arrays.return_pressure + 1e6, arrays.supply_pressure - 1e6)
        yield np.concatenate([q, v, p1, p2]), rng.uniform(-1.0, 1.0, 2)


def lumped(plant, model, t, x, u):
    x4, x5, xdot = np.full(2, np.nan), np.full(2, np.nan), np.empty(8)
    lumped_disturbances(plant, make_workspace(plant), model, make_workspace(model), t, x, u,
                        xdot, x4, x5)
    return x4, x5


def test_a_plant_that_is_its_model_has_no_lumped_disturbance(leg, leg_plants):
    plant, model = leg_plants()
    rng = np.random.default_rng(1)
    for x, u in random_states(leg, rng):
        x4, x5 = lumped(plant, model, 0.3, x, u)
        np.testing.assert_allclose(x4, 0.0, atol=ATOL_X4)
        np.testing.assert_allclose(x5, 0.0, atol=ATOL_X5)


def test_joint_viscous_friction_is_mismatched(leg, leg_plants):
    damping = np.array([30.0, 12.0])  # [N m s/rad]
    plant, model = leg_plants(joint_viscous=damping)
    rng = np.random.default_rng(2)
    for x, u in random_states(leg, rng):
        x4, x5 = lumped(plant, model, 0.0, x, u)
        q, v = x[:2], x[2:4]
        expected = -np.linalg.solve(leg.mass_matrix(q), damping * v)  # [rad/s^2]
        np.testing.assert_allclose(x4, expected, rtol=1e-9, atol=ATOL_X4)
        np.testing.assert_allclose(x5, 0.0, atol=ATOL_X5)


def test_a_pressure_rate_disturbance_is_matched(leg, leg_plants):
    arrays = actuator_arrays(leg)
    amplitude, omega, t = 2.0e7, 3.0, 0.4  # [Pa/s], [rad/s], [s]
    plant, model = leg_plants(matched_amplitude=np.full((2, 1), amplitude),
                              matched_omega=np.array([omega]), matched_to_p1=np.ones(2),
                              matched_to_p2=np.ones(2))
    f = amplitude * np.sin(omega * t)  # w1 = w2 = f [Pa/s]
    rng = np.random.default_rng(3)
    for x, u in random_states(leg, rng):
        x4, x5 = lumped(plant, model, t, x, u)
        np.testing.assert_allclose(x4, 0.0, atol=ATOL_X4)
        np.testing.assert_allclose(x5, (arrays.area_cap - arrays.area_rod) * f, rtol=0,
                                   atol=ATOL_X5)
        assert np.all(x5 > 1000.0)  # [N/s]: well above the round-off
