"""Actuator coordinates c(q) and J_a(q) = dc/dq from the pivot frames' kinematics."""

from __future__ import annotations

import numpy as np

from hydftc.actuators.parameters import KIND_LINKAGE, KIND_ROTARY
from hydftc.compiler.jit import compiled
from hydftc.model.linkage import four_bar_length


@compiled
def actuator_geometry(
    kind: np.ndarray, joint: np.ndarray, base_frame: np.ndarray, rod_frame: np.ndarray,
    linkage: np.ndarray, q: np.ndarray, frame_position: np.ndarray, frame_jacobian: np.ndarray,
    length: np.ndarray, jacobian: np.ndarray,
) -> None:
    """Cylinder coordinates c (n_a,) [m] and J_a = dc/dq (n_a, n) from the pivot frames.

    For a cylinder c = |p_rod - p_base| and dc/dq = e^T (J_rod - J_base) with e the unit vector
    from base to rod pivot (pins on any bodies: a row may have several non-zeros); a rotary
    actuator has c = q_i and dc/dq = e_i; a cylinder through a four-bar has the closed form of
    `hydftc.model.linkage.four_bar_length` of q_i in entry i.

    Args:
        kind: Actuator kind per cylinder (n_a,) (`hydftc.actuators.parameters.KIND_*`).
        joint: Joint index of each cylinder (n_a,) (a rotary or linkage one's coordinate).
        base_frame: Frame index of each cylinder's base pivot (n_a,).
        rod_frame: Frame index of each cylinder's rod pivot (n_a,).
        linkage: Four-bar constants per cylinder (n_a, LINKAGE_SIZE) (KIND_LINKAGE rows only).
        q: Joint positions (n,) [rad].
        frame_position: Frame origins (nf, 3) [m].
        frame_jacobian: Frame linear Jacobians (nf, 3, n) [m/rad].
        length: Output c (n_a,) [m] ([rad] on a rotary actuator's entry).
        jacobian: Output J_a (n_a, n) [m/rad] ([-] on a rotary actuator's row).
    """
    n = q.shape[0]
    for i in range(length.shape[0]):
        for j in range(n):
            jacobian[i, j] = 0.0
        if kind[i] == KIND_ROTARY:
            length[i] = q[joint[i]]
            jacobian[i, joint[i]] = 1.0
            continue
        if kind[i] == KIND_LINKAGE:
            length[i], jacobian[i, joint[i]] = four_bar_length(q[joint[i]], linkage[i])
            continue
        base = base_frame[i]
        rod = rod_frame[i]
        d0 = frame_position[rod, 0] - frame_position[base, 0]
        d1 = frame_position[rod, 1] - frame_position[base, 1]
        d2 = frame_position[rod, 2] - frame_position[base, 2]
        c = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        length[i] = c
        for j in range(n):
            jacobian[i, j] = (
                d0 * (frame_jacobian[rod, 0, j] - frame_jacobian[base, 0, j])
                + d1 * (frame_jacobian[rod, 1, j] - frame_jacobian[base, 1, j])
                + d2 * (frame_jacobian[rod, 2, j] - frame_jacobian[base, 2, j])
            ) / c


@compiled
def valve_geometry(
    valve_of: np.ndarray, weight: np.ndarray, cylinder_length: np.ndarray,
    cylinder_jacobian: np.ndarray, length: np.ndarray, jacobian: np.ndarray,
) -> None:
    """Each valve's virtual coordinate (n_v,) [m] and its row of J_v (n_v, n) [m/rad].

    A valve of one cylinder copies that cylinder's c and row of J_a; a valve group's are the
    weighted sums sum_k w_k c_k and sum_k w_k J_a,k with w_k = A1_k / sum A1
    (`hydftc.model.valve_groups`). The branch is on the valves' structure, not on the state.

    Args:
        valve_of: Valve of each cylinder (n_a,).
        weight: w_k of each cylinder (n_a,) [-].
        cylinder_length: c_k (n_a,) [m].
        cylinder_jacobian: J_a (n_a, n) [m/rad].
        length: Output c per valve (n_v,) [m].
        jacobian: Output J_v (n_v, n) [m/rad].
    """
    n = jacobian.shape[1]
    for g in range(length.shape[0]):
        members = 0
        first = 0
        for k in range(valve_of.shape[0]):
            if valve_of[k] == g:
                members += 1
                first = k
        if members == 1:
            length[g] = cylinder_length[first]
            for j in range(n):
                jacobian[g, j] = cylinder_jacobian[first, j]
            continue
        length[g] = 0.0
        for j in range(n):
            jacobian[g, j] = 0.0
        for k in range(valve_of.shape[0]):
            if valve_of[k] == g:
                length[g] += weight[k] * cylinder_length[k]
                for j in range(n):
                    jacobian[g, j] += weight[k] * cylinder_jacobian[k, j]
