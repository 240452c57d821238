"""The force allocation of eq. (30) for n_v >= n valves, against its closed forms."""

import numpy as np
import pytest

from hydftc.actuators.parameters import actuator_arrays
from hydftc.controllers.allocation import allocate_forces, allocated_forces
from hydftc.plant.linalg import solve_general

TAU = np.array([120.0, -80.0, 30.0])  # (3,) [N m] a desired torque
Q = np.array([0.2, 1.1, -0.3])  # (3,) [rad] a pose inside planar3's ranges
ROUNDOFF = 1e-12  # relative: an n x n Cholesky solve on entries of one scale


def compiled(act, jacobian, torque):
    """`allocate_forces` with its scratch, as the law calls it (alpha2 (n_v,) [N])."""
    n_v, n = jacobian.shape
    out = np.zeros(n_v)
    allocate_forces(act, np.ascontiguousarray(jacobian), torque.copy(), np.zeros((n, n)),
                    np.zeros((n, n)), np.zeros(n), out)
    return out


def test_two_identical_cylinders_take_half_the_force_each(planar3_each):
    """Twins with equal rows of J_v and equal F_max: alpha_a = alpha_b = the single solve / 2.

    The closed form: with rows j_a = j_b and weights w_a = w_b, W^-1 J_v (J_v^T W^-1 J_v)^-1
    tau gives both twins half of the force one cylinder on their row would need.
    """
    act = actuator_arrays(planar3_each)
    jac = planar3_each.valve_jacobian(Q)  # (4, 3)
    single = np.linalg.solve(jac[[0, 1, 3]].T, TAU)  # (3,) one actuator per joint
    alpha = compiled(act, jac, TAU)  # (4,)
    np.testing.assert_allclose(alpha, [single[0], single[1] / 2, single[1] / 2, single[2]],
                               rtol=ROUNDOFF, atol=0.0)
    np.testing.assert_allclose(jac.T @ alpha, TAU, rtol=ROUNDOFF, atol=0.0)
    np.testing.assert_allclose(alpha, allocated_forces(jac, act, TAU), rtol=ROUNDOFF, atol=0.0)


def test_unequal_cylinders_share_by_their_force_capacity(planar3_each):
    """One joint, two valves of unequal capacity: alpha_k proportional to F_max,k^2 j_k.

    For one joint (n = 1, J_v = column j) the weighted least-norm solution is
    alpha_k = F_max,k^2 j_k tau / sum_l F_max,l^2 j_l^2; here the twin 2b's cap area is
    doubled (its F_max twice), so it takes four times 2a's force.
    """
    act = actuator_arrays(planar3_each)
    act = act._replace(area_cap=act.area_cap * np.array([1.0, 1.0, 2.0, 1.0]))
    column = planar3_each.valve_jacobian(Q)[1:3, 1:2]  # (2, 1): the twins on j2
    capacity = (act.area_cap[1:3] * act.supply_pressure[1:3]) ** 2  # (2,) [N^2]
    expected = capacity * column[:, 0] * TAU[1] / np.sum(capacity * column[:, 0] ** 2)
    sub = act._replace(**{f: getattr(act, f)[1:3] for f in ("area_cap", "supply_pressure")})
    alpha = compiled(sub, column, TAU[1:2])
    np.testing.assert_allclose(alpha, expected, rtol=ROUNDOFF, atol=0.0)
    assert alpha[1] / alpha[0] == pytest.approx(4.0, rel=ROUNDOFF)


def test_one_valve_per_joint_is_the_transposed_solve_bit_for_bit(planar3):
    """n_v = n: the paper's J_v^T alpha2 = tau_d by Gaussian elimination, unchanged."""
    act = actuator_arrays(planar3)
    jac = planar3.valve_jacobian(Q)  # (3, 3)
    expected = np.zeros(3)
    solve_general(np.ascontiguousarray(jac.T), TAU.copy(), expected)
    np.testing.assert_array_equal(compiled(act, jac, TAU), expected)
    np.testing.assert_allclose(allocated_forces(jac, act, TAU), expected, rtol=ROUNDOFF)
