"""Force allocation: the valve forces that give a joint torque, for n_v >= n valves.

Eq. (30) asks for the actuator forces alpha2 with J_v^T alpha2 = tau_d. With one valve per
joint (n_v = n) J_v^T is square and the solve is exact. With more valves than joints (a valve
for each cylinder, n_v > n) the forces are the weighted least-norm solution

    alpha2 = W^-1 J_v (J_v^T W^-1 J_v)^-1 tau_d,   W = diag(1 / F_max,k^2),

F_max,k = A1_k P_s,k [N] (the force of valve k's cap side at supply pressure): the solution of
J_v^T alpha2 = tau_d that minimises sum_k (alpha2_k / F_max,k)^2, i.e. each actuator's use of
its own force capacity (docs/assumptions.md A111). Two identical cylinders on one joint get
half the torque's force each. J_v^T W^-1 J_v is n x n and symmetric positive definite where
J_v has full column rank (checked at load, A106): one Cholesky solve per sample.
"""

from __future__ import annotations

import numpy as np

from hydftc.actuators.parameters import ActuatorArrays
from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.plant.linalg import solve_general, solve_spd


@per_sample_inline
def capacity_squared(act: ActuatorArrays, i: int) -> float:
    """F_max,i^2 = (A1_i P_s,i)^2 of valve i [N^2]: W^-1's entry i."""
    capacity = act.area_cap[i] * act.supply_pressure[i]
    return capacity * capacity


@per_sample
def allocate_forces(
    act: ActuatorArrays, jacobian: np.ndarray, torque: np.ndarray, matrix: np.ndarray,
    cholesky: np.ndarray, scratch: np.ndarray, out: np.ndarray,
) -> None:
    """The valve forces alpha2 (n_v,) [N] whose J_v^T alpha2 is torque (n,) [N m].

    Args:
        act: The valves' arrays (areas, supply pressures: the weights W).
        jacobian: J_v (n_v, n) [m/rad].
        torque: tau_d (n,) [N m]; destroyed where n_v = n.
        matrix: Scratch (n, n).
        cholesky: Scratch (n, n).
        scratch: Scratch (n,).
        out: alpha2 (n_v,) [N].

    With n_v = n this is the solve of J_v^T alpha2 = tau_d by Gaussian elimination (the
    paper's, bit for bit); with n_v > n the weighted least-norm solution of the module's
    docstring.
    """
    n_v, n = jacobian.shape[0], jacobian.shape[1]
    if n_v == n:
        for i in range(n):
            for j in range(n):
                matrix[i, j] = jacobian[j, i]
        solve_general(matrix, torque, out)
        return
    for a in range(n):
        for b in range(a + 1):
            total = 0.0
            for i in range(n_v):
                total += jacobian[i, a] * capacity_squared(act, i) * jacobian[i, b]
            matrix[a, b] = total
            matrix[b, a] = total
    solve_spd(matrix, torque, cholesky, scratch)
    for i in range(n_v):
        total = 0.0
        for j in range(n):
            total += jacobian[i, j] * scratch[j]
        out[i] = capacity_squared(act, i) * total


def allocated_forces(jacobian: np.ndarray, act: ActuatorArrays, torque: np.ndarray) -> np.ndarray:
    """`allocate_forces` in NumPy: alpha2 (n_v,) [N] for J_v (n_v, n), tau (n,) [N m].

    For the initial state and checks; n_v = n solves J_v^T alpha2 = tau exactly.
    """
    jacobian = np.asarray(jacobian, dtype=float)
    if jacobian.shape[0] == jacobian.shape[1]:
        return np.linalg.solve(jacobian.T, torque)
    w_inv = (np.asarray(act.area_cap) * np.asarray(act.supply_pressure)) ** 2  # (n_v,) [N^2]
    weighted = w_inv[:, None] * jacobian  # (n_v, n)
    return weighted @ np.linalg.solve(jacobian.T @ weighted, torque)
