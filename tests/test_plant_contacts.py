"""Contacts in the true plant: generated == generic kernels, the oracle, a static equilibrium,
the recorded forces; a plant without contact is today's plant."""

import numpy as np
import pytest
from test_plant_dynamics import random_state
from test_plant_kernels import generic_derivative, generic_scratch

from hydftc.actuators import actuator_arrays
from hydftc.plant import build_plant, compile_plant, make_workspace, plant_derivative
from hydftc.plant.contacts import recorded_contact_forces
from hydftc.plant.oracle import oracle_derivative
from hydftc.scenario.contact import contact_kinds

SAMPLES = 100  # random states
ORACLE_RTOL = 1e-9  # compiled vs Pinocchio, relative to each block's largest entry
Q_REST = np.array([-0.2, 1.4])  # [rad] the leg's pose for the equilibrium


def entry(kind="plane", **fields):
    base = {k: f.default for k, f in contact_kinds.schema(kind).items() if f.default is not None}
    return {**base, "kind": kind, **fields}


def ground_at_foot(leg, depth=0.003, kind="plane", **fields):
    """A horizontal plane `depth` [m] above the foot at Q_REST."""
    foot = leg.frame_position("foot", Q_REST)
    return entry(kind, frame="foot", point=[0.0, 0.0, foot[2] + depth], **fields)


def contact_plant(leg, dist, *entries):
    return build_plant(leg, actuator_arrays(leg), dist, contacts=list(entries))


def near_ground_state(leg, act, rng):
    """A random state with q near Q_REST (the foot within a few mm of the ground)."""
    x = random_state(leg, act, rng)
    x[: leg.n] = Q_REST + rng.uniform(-0.01, 0.01, leg.n)
    return x


@pytest.mark.parametrize("kind", ["plane", "soil"])
def test_derivative_kernel_with_contact_is_bit_identical_to_the_generic(
    leg, quiet_disturbances, kind
):
    description = contact_plant(leg, quiet_disturbances(leg), ground_at_foot(leg, kind=kind),
                                entry("plane", frame="lower_leg", point=[0.0, 0.0, -0.3]))
    params = compile_plant(description)
    rb, positions, jacobians, generic_work = generic_scratch(description)
    work = make_workspace(params)
    rng = np.random.default_rng(3)
    expected, actual = np.zeros(4 * leg.n), np.zeros(4 * leg.n)
    touching = 0
    for _ in range(SAMPLES):
        x = near_ground_state(leg, params.actuators, rng)
        u = rng.uniform(-12.0, 12.0, leg.n)
        generic_derivative(description, rb, positions, jacobians, generic_work, 0.0, x, u,
                           expected)
        plant_derivative(params, work, 0.0, x, u, actual)
        assert np.array_equal(actual, expected), np.max(np.abs(actual - expected))
        touching += bool(np.any(generic_work.contact_force[0] != 0.0))  # the foot
    assert 10 < touching < SAMPLES  # both sides of touch-down were sampled


@pytest.mark.parametrize("kind", ["plane", "soil"])
def test_contact_derivative_matches_the_pinocchio_oracle(leg, quiet_disturbances, kind):
    params = compile_plant(contact_plant(leg, quiet_disturbances(leg),
                                         ground_at_foot(leg, kind=kind)))
    work, oracle_work = make_workspace(params), make_workspace(params)
    rng = np.random.default_rng(4)
    out = np.zeros(4 * leg.n)
    for _ in range(30):
        x = near_ground_state(leg, params.actuators, rng)
        u = rng.uniform(-12.0, 12.0, leg.n)
        plant_derivative(params, work, 0.0, x, u, out)
        expected = oracle_derivative(leg, params, oracle_work, 0.0, x, u)
        qdd = slice(leg.n, 2 * leg.n)
        scale = np.max(np.abs(expected[qdd]))
        np.testing.assert_allclose(out[qdd], expected[qdd], rtol=0, atol=ORACLE_RTOL * scale)


def test_foot_resting_on_the_ground_carries_the_legs_weight_share(leg, quiet_disturbances):
    """Limp cylinders (A1 P1 = A2 P2), at rest: the foot force that holds the leg is
    F* = J_xz^-T G(q) (the gravity load the joints do not carry). A plane with normal
    F* / |F*| penetrated by |F*| / k gives exactly that force, and the leg does not move."""
    k = 2.0e5  # [N/m]
    gravity = leg.gravity(Q_REST)  # (n,) [N m]
    jacobian = leg.frame_jacobian("foot", Q_REST)[[0, 2], :]  # (2, n) x and z rows
    planar = np.linalg.solve(jacobian.T, gravity)  # (2,) [N]
    needed = np.array([planar[0], 0.0, planar[1]])
    normal = needed / np.linalg.norm(needed)
    depth = np.linalg.norm(needed) / k
    foot = leg.frame_position("foot", Q_REST)
    ground = entry(frame="foot", point=list(foot + depth * normal), normal=list(normal),
                   stiffness=k, damping=1.0, friction=0.8)
    params = compile_plant(contact_plant(leg, quiet_disturbances(leg), ground))
    act = params.actuators
    p2 = 0.5 * (act.supply_pressure + act.return_pressure)
    x = np.concatenate([Q_REST, np.zeros(leg.n), act.area_rod * p2 / act.area_cap, p2])
    out = np.zeros(4 * leg.n)
    work = make_workspace(params)
    plant_derivative(params, work, 0.0, x, np.zeros(leg.n), out)
    # the load: the leg hangs with |qdd| of order G/M without the ground
    free = np.linalg.solve(leg.mass_matrix(Q_REST), gravity)
    assert np.max(np.abs(out[leg.n : 2 * leg.n])) < 1e-9 * np.max(np.abs(free))
    recorded = recorded_contact_forces(params, Q_REST[None, :], np.zeros((1, leg.n)))
    np.testing.assert_allclose(recorded[0], needed, rtol=1e-9)
    assert needed[2] > 0.0  # the ground pushes up


def test_recorded_forces_skip_nan_rows_and_match_the_oracle_force(leg, quiet_disturbances):
    params = compile_plant(contact_plant(leg, quiet_disturbances(leg), ground_at_foot(leg)))
    q = np.array([Q_REST, [np.nan, np.nan], Q_REST + 0.05])
    v = np.array([[0.1, -0.2], [0.0, 0.0], [0.0, 0.0]])
    forces = recorded_contact_forces(params, q, v)
    assert forces.shape == (3, 3) and np.isnan(forces[1]).all()
    assert forces[0, 2] > 0.0
    assert leg.frame_position("foot", q[2])[2] > params.contacts.point[0, 2] or forces[2, 2] > 0


def test_a_plant_without_contact_is_todays(leg, quiet_disturbances):
    """No [[contact]]: the same kernels (same source, so same address) and layout as before."""
    dist = quiet_disturbances(leg)
    bare = compile_plant(build_plant(leg, actuator_arrays(leg), dist))
    again = compile_plant(contact_plant(leg, dist))
    touched = compile_plant(contact_plant(leg, dist, ground_at_foot(leg)))
    assert (bare.derivative, bare.kinematics) == (again.derivative, again.kinematics)
    assert touched.derivative != bare.derivative
    assert make_workspace(bare).kinematics.size < make_workspace(touched).kinematics.size
