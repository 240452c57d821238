"""Actuator coordinates c(q) and J_a(q) = dc/dq from the pivot frames' kinematics."""

from __future__ import annotations

import numpy as np

from hydftc.actuators.parameters import KIND_LINKAGE, KIND_ROTARY
from hydftc.compiler.jit import kernel
from hydftc.model.linkage import four_bar_length


@kernel
def actuator_geometry(
    kind: np.ndarray, base_frame: np.ndarray, rod_frame: np.ndarray, linkage: np.ndarray,
    q: np.ndarray, frame_position: np.ndarray, frame_jacobian: np.ndarray, length: np.ndarray,
    jacobian: np.ndarray,
) -> None:
    """Actuator coordinates c (n,) [m] and J_a = dc/dq (n, n) from the pivot frames.

    For a cylinder c = |p_rod - p_base| and dc/dq = e^T (J_rod - J_base) with e the unit vector
    from base to rod pivot (pins on any bodies: a row may have several non-zeros); a rotary
    actuator has c = q_i and dc/dq = e_i; a cylinder through a four-bar has the closed form of
    `hydftc.model.linkage.four_bar_length` of q_i in entry i.

    Args:
        kind: Actuator kind per joint (n,) (`hydftc.actuators.parameters.KIND_*`).
        base_frame: Frame index of each cylinder's base pivot (n,).
        rod_frame: Frame index of each cylinder's rod pivot (n,).
        linkage: Four-bar constants per actuator (n, LINKAGE_SIZE) (KIND_LINKAGE rows only).
        q: Joint positions (n,) [rad].
        frame_position: Frame origins (nf, 3) [m].
        frame_jacobian: Frame linear Jacobians (nf, 3, n) [m/rad].
        length: Output c (n,) [m] ([rad] on a rotary actuator's entry).
        jacobian: Output J_a (n, n) [m/rad] ([-] on a rotary actuator's row).
    """
    n = q.shape[0]
    for i in range(n):
        for j in range(n):
            jacobian[i, j] = 0.0
        if kind[i] == KIND_ROTARY:
            length[i] = q[i]
            jacobian[i, i] = 1.0
            continue
        if kind[i] == KIND_LINKAGE:
            length[i], jacobian[i, i] = four_bar_length(q[i], linkage[i])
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
