"""Numba rigid-body kernels over a `KinematicTree`: kinematics, CRBA, RNEA, frame Jacobians.

Featherstone's spatial algebra, written out with 3-vectors. Every spatial quantity is expressed in
world coordinates at the world origin (Plücker coordinates of the fixed frame), so no coordinate
transform is needed when moving along the tree:

* a motion vector is ``(w, v)``: angular velocity [rad/s] and velocity of the body point at the
  world origin [m/s], stored as a 6-array ``[w, v]``;
* a force vector is ``(n, f)``: moment about the world origin [N m] and force [N], ``[n, f]``;
* the spatial inertia of a body of mass ``m``, COM ``c`` and rotational inertia ``I_c`` (world
  axes) is kept as ``(m, h = m c, I_o = I_c + m (|c|^2 E - c c^T))``; it maps a motion ``(w, v)``
  to the momentum ``(I_o w + h x v, m v - h x w)``;
* joint ``i`` of world axis ``z`` through the point ``p`` has the motion subspace
  ``S = (z, p x z)`` if revolute and ``S = (0, z)`` if prismatic.

All public kernels take the tree first and write into caller-provided arrays; they expect
C-contiguous float64 arrays of the documented shapes and do not check them (hot path). Joint
``i``'s coordinates are ``q[i]`` [rad or m] and ``v[i]`` [rad/s or m/s]; generalized forces are
[N m] for revolute and [N] for prismatic joints.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import compiled, compiled_inline
from hydftc.model.tree import JOINT_REVOLUTE, KinematicTree

__all__ = [
    "RigidBodyWorkspace",
    "bias_forces",
    "forward_kinematics",
    "frame_linear_jacobians",
    "frame_positions",
    "gravity_forces",
    "mass_matrix",
    "make_rigid_body_workspace",
    "rigid_body_terms",
    "rigid_body_terms_ws",
]

_njit = compiled
# The passes are inlined (numba IR) into the public kernels, and `rigid_body_terms_ws` into its
# callers: a non-inlined call passes the whole `KinematicTree` by value and reference-counts each
# of its arrays (~0.2 us per call, measured at n = 3). Costs compile time only.
_njit_inline = compiled_inline


# --- workspace --------------------------------------------------------------------------------


class RigidBodyWorkspace(NamedTuple):
    """Scratch arrays of the tree passes, allocated once per tree (`make_rigid_body_workspace`).

    `rigid_body_terms_ws` writes every intermediate here instead of allocating;
    after a call the per-joint fields hold the kinematics and inertias at the last q.

    Attributes:
        rotation: World rotation of each joint frame [-]. # (n, 3, 3)
        position: World origin of each joint frame [m]. # (n, 3)
        subspace: World motion subspace S of each joint. # (n, 6)
        first_moment: h = m c of each body at the world origin [kg m]. # (n, 3)
        inertia: I_o of each body at the world origin [kg m^2]. # (n, 3, 3)
        composite_mass: Subtree masses (CRBA) [kg]. # (n,)
        composite_first_moment: Subtree h (CRBA) [kg m]. # (n, 3)
        composite_inertia: Subtree I_o (CRBA) [kg m^2]. # (n, 3, 3)
        velocity: Body spatial velocities (RNEA). # (n, 6)
        acceleration: Body spatial accelerations, base at -gravity (RNEA). # (n, 6)
        force: Body forces, then subtree forces (RNEA) [N m, N]. # (n, 6)
        joint_rotation: Scratch rotation of one joint's motion [-]. # (3, 3)
        local_rotation: Scratch joint-frame rotation in the parent frame [-]. # (3, 3)
        local_position: Scratch joint-frame origin in the parent frame [m]. # (3,)
        com: Scratch world COM of one body [m]. # (3,)
        rotated_inertia: Scratch R I_c of one body [kg m^2]. # (3, 3)
        spatial: Scratch spatial 6-vector. # (6,)
    """

    rotation: np.ndarray
    position: np.ndarray
    subspace: np.ndarray
    first_moment: np.ndarray
    inertia: np.ndarray
    composite_mass: np.ndarray
    composite_first_moment: np.ndarray
    composite_inertia: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    force: np.ndarray
    joint_rotation: np.ndarray
    local_rotation: np.ndarray
    local_position: np.ndarray
    com: np.ndarray
    rotated_inertia: np.ndarray
    spatial: np.ndarray


@_njit
def make_rigid_body_workspace(tree: KinematicTree) -> RigidBodyWorkspace:
    """Allocate the scratch arrays of the tree passes for ``tree`` (once, outside the hot path)."""
    n = tree.parent.shape[0]
    return RigidBodyWorkspace(
        np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 6)), np.zeros((n, 3)),
        np.zeros((n, 3, 3)), np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3)),
        np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((3, 3)),
        np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.zeros((3, 3)), np.zeros(6),
    )


# --- passes over the tree ---------------------------------------------------------------------
# The passes index the workspace and tree arrays element by element: a row view such as R[i] or a
# slice assignment costs a reference-count pair (atomic) or a defensive copy in numba, which at
# n = 2 dominated the arithmetic.


@_njit_inline
def _forward_kinematics(
    tree: KinematicTree, ws: RigidBodyWorkspace, q: np.ndarray, R_out: np.ndarray,
    p_out: np.ndarray,
) -> None:
    """Write the world rotation R_out (n, 3, 3) and origin p_out (n, 3) of each joint frame."""
    R_joint = ws.joint_rotation
    R_local = ws.local_rotation
    p_local = ws.local_position
    P = tree.placement_rotation
    axis = tree.axis
    for i in range(tree.parent.shape[0]):
        if tree.joint_kind[i] == JOINT_REVOLUTE:
            c = np.cos(q[i])
            s = np.sin(q[i])
            t = 1.0 - c
            x, y, z = axis[i, 0], axis[i, 1], axis[i, 2]
            R_joint[0, 0] = c + t * x * x
            R_joint[0, 1] = t * x * y - s * z
            R_joint[0, 2] = t * x * z + s * y
            R_joint[1, 0] = t * x * y + s * z
            R_joint[1, 1] = c + t * y * y
            R_joint[1, 2] = t * y * z - s * x
            R_joint[2, 0] = t * x * z - s * y
            R_joint[2, 1] = t * y * z + s * x
            R_joint[2, 2] = c + t * z * z
            for r in range(3):
                for k in range(3):
                    R_local[r, k] = (
                        P[i, r, 0] * R_joint[0, k] + P[i, r, 1] * R_joint[1, k]
                        + P[i, r, 2] * R_joint[2, k]
                    )
                p_local[r] = tree.placement_translation[i, r]
        else:
            for r in range(3):
                for k in range(3):
                    R_local[r, k] = P[i, r, k]
                p_local[r] = (
                    P[i, r, 0] * axis[i, 0] + P[i, r, 1] * axis[i, 1] + P[i, r, 2] * axis[i, 2]
                )
            for r in range(3):
                p_local[r] = tree.placement_translation[i, r] + q[i] * p_local[r]
        parent = tree.parent[i]
        if parent < 0:
            for r in range(3):
                for k in range(3):
                    R_out[i, r, k] = R_local[r, k]
                p_out[i, r] = p_local[r]
        else:
            for r in range(3):
                for k in range(3):
                    R_out[i, r, k] = (
                        R_out[parent, r, 0] * R_local[0, k] + R_out[parent, r, 1] * R_local[1, k]
                        + R_out[parent, r, 2] * R_local[2, k]
                    )
            for r in range(3):
                p_out[i, r] = (
                    R_out[parent, r, 0] * p_local[0] + R_out[parent, r, 1] * p_local[1]
                    + R_out[parent, r, 2] * p_local[2]
                )
            for r in range(3):
                p_out[i, r] += p_out[parent, r]


@_njit_inline
def _motion_subspaces(tree: KinematicTree, R: np.ndarray, p: np.ndarray, S_out: np.ndarray) -> None:
    """Write each joint's world motion subspace, (z, p x z) or (0, z), into S_out (n, 6)."""
    axis = tree.axis
    for i in range(tree.parent.shape[0]):
        z0 = R[i, 0, 0] * axis[i, 0] + R[i, 0, 1] * axis[i, 1] + R[i, 0, 2] * axis[i, 2]
        z1 = R[i, 1, 0] * axis[i, 0] + R[i, 1, 1] * axis[i, 1] + R[i, 1, 2] * axis[i, 2]
        z2 = R[i, 2, 0] * axis[i, 0] + R[i, 2, 1] * axis[i, 1] + R[i, 2, 2] * axis[i, 2]
        if tree.joint_kind[i] == JOINT_REVOLUTE:
            S_out[i, 0] = z0
            S_out[i, 1] = z1
            S_out[i, 2] = z2
            S_out[i, 3] = p[i, 1] * z2 - p[i, 2] * z1
            S_out[i, 4] = p[i, 2] * z0 - p[i, 0] * z2
            S_out[i, 5] = p[i, 0] * z1 - p[i, 1] * z0
        else:
            S_out[i, 0] = 0.0
            S_out[i, 1] = 0.0
            S_out[i, 2] = 0.0
            S_out[i, 3] = z0
            S_out[i, 4] = z1
            S_out[i, 5] = z2


@_njit_inline
def _world_inertias(tree: KinematicTree, ws: RigidBodyWorkspace) -> None:
    """Spatial inertia of each body at the world origin into ws.first_moment, ws.inertia."""
    R = ws.rotation
    p = ws.position
    h_out = ws.first_moment
    Io_out = ws.inertia
    c = ws.com
    RI = ws.rotated_inertia
    com = tree.com
    Ic = tree.inertia_com
    for i in range(tree.parent.shape[0]):
        m = tree.mass[i]
        for k in range(3):
            c[k] = R[i, k, 0] * com[i, 0] + R[i, k, 1] * com[i, 1] + R[i, k, 2] * com[i, 2]
        for k in range(3):
            c[k] += p[i, k]
            h_out[i, k] = m * c[k]
        for r in range(3):
            for s in range(3):
                RI[r, s] = (
                    R[i, r, 0] * Ic[i, 0, s] + R[i, r, 1] * Ic[i, 1, s] + R[i, r, 2] * Ic[i, 2, s]
                )
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for r in range(3):
            for s in range(3):
                rotated = RI[r, 0] * R[i, s, 0] + RI[r, 1] * R[i, s, 1] + RI[r, 2] * R[i, s, 2]
                Io_out[i, r, s] = rotated - m * c[r] * c[s] + (m * cc if r == s else 0.0)


@_njit_inline
def _inertia_times(
    m: float, h: np.ndarray, Io: np.ndarray, b: int, mv: np.ndarray, a: int
) -> tuple[float, float, float, float, float, float]:
    """Inertia (m, h[b], Io[b]) times the motion mv[a] = (w, v): (Io w + h x v, m v - h x w)."""
    w0, w1, w2 = mv[a, 0], mv[a, 1], mv[a, 2]
    v0, v1, v2 = mv[a, 3], mv[a, 4], mv[a, 5]
    h0, h1, h2 = h[b, 0], h[b, 1], h[b, 2]
    n0 = Io[b, 0, 0] * w0 + Io[b, 0, 1] * w1 + Io[b, 0, 2] * w2
    n1 = Io[b, 1, 0] * w0 + Io[b, 1, 1] * w1 + Io[b, 1, 2] * w2
    n2 = Io[b, 2, 0] * w0 + Io[b, 2, 1] * w1 + Io[b, 2, 2] * w2
    n0 += h1 * v2 - h2 * v1
    n1 += h2 * v0 - h0 * v2
    n2 += h0 * v1 - h1 * v0
    f0 = w1 * h2 - w2 * h1
    f1 = w2 * h0 - w0 * h2
    f2 = w0 * h1 - w1 * h0
    f0 += m * v0
    f1 += m * v1
    f2 += m * v2
    return n0, n1, n2, f0, f1, f2


@_njit_inline
def _crba(tree: KinematicTree, ws: RigidBodyWorkspace, M_out: np.ndarray) -> None:
    """Composite-rigid-body algorithm: write M(q) (full, with armature) into M_out (n, n)."""
    n = tree.parent.shape[0]
    S = ws.subspace
    m_c = ws.composite_mass  # composite inertias of the subtrees # (n,)
    h_c = ws.composite_first_moment  # (n, 3)
    Io_c = ws.composite_inertia  # (n, 3, 3)
    for i in range(n):
        m_c[i] = tree.mass[i]
        for r in range(3):
            h_c[i, r] = ws.first_moment[i, r]
            for s in range(3):
                Io_c[i, r, s] = ws.inertia[i, r, s]
    for i in range(n - 1, -1, -1):  # children have larger indices than their parents
        parent = tree.parent[i]
        if parent >= 0:
            m_c[parent] += m_c[i]
            for r in range(3):
                h_c[parent, r] += h_c[i, r]
                for s in range(3):
                    Io_c[parent, r, s] += Io_c[i, r, s]
    for i in range(n):
        for j in range(n):
            M_out[i, j] = 0.0
    for j in range(n):
        f0, f1, f2, f3, f4, f5 = _inertia_times(m_c[j], h_c, Io_c, j, S, j)
        i = j
        while i >= 0:
            M_out[i, j] = (
                S[i, 0] * f0 + S[i, 1] * f1 + S[i, 2] * f2 + S[i, 3] * f3 + S[i, 4] * f4
                + S[i, 5] * f5
            )
            M_out[j, i] = M_out[i, j]
            i = tree.parent[i]
        M_out[j, j] += tree.armature[j]


@_njit_inline
def _rnea_zero_acceleration(
    tree: KinematicTree, ws: RigidBodyWorkspace, v: np.ndarray, out: np.ndarray
) -> None:
    """Recursive Newton-Euler with qdd = 0: write C(q, v) v + G(q) into out (n,)."""
    n = tree.parent.shape[0]
    S = ws.subspace
    h = ws.first_moment
    Io = ws.inertia
    V = ws.velocity  # body spatial velocities
    A = ws.acceleration  # body spatial accelerations, base accelerating at -gravity
    F = ws.force  # body forces, then subtree forces
    tmp = ws.spatial
    for i in range(n):
        parent = tree.parent[i]
        if parent < 0:
            for k in range(3):
                V[i, k] = 0.0
                V[i, 3 + k] = 0.0
                A[i, k] = 0.0
                A[i, 3 + k] = -tree.gravity[k]
        else:
            for k in range(6):
                V[i, k] = V[parent, k]
                A[i, k] = A[parent, k]
        for k in range(6):
            V[i, k] += S[i, k] * v[i]
        # motion cross product V[i] x S[i]: (w x ws, w x vs + v x ws)
        tmp[0] = V[i, 1] * S[i, 2] - V[i, 2] * S[i, 1]
        tmp[1] = V[i, 2] * S[i, 0] - V[i, 0] * S[i, 2]
        tmp[2] = V[i, 0] * S[i, 1] - V[i, 1] * S[i, 0]
        tmp[3] = V[i, 1] * S[i, 5] - V[i, 2] * S[i, 4]
        tmp[4] = V[i, 2] * S[i, 3] - V[i, 0] * S[i, 5]
        tmp[5] = V[i, 0] * S[i, 4] - V[i, 1] * S[i, 3]
        tmp[3] += V[i, 4] * S[i, 2] - V[i, 5] * S[i, 1]
        tmp[4] += V[i, 5] * S[i, 0] - V[i, 3] * S[i, 2]
        tmp[5] += V[i, 3] * S[i, 1] - V[i, 4] * S[i, 0]
        for k in range(6):
            A[i, k] += tmp[k] * v[i]
        m = tree.mass[i]
        F[i, 0], F[i, 1], F[i, 2], F[i, 3], F[i, 4], F[i, 5] = _inertia_times(m, h, Io, i, A, i)
        n0, n1, n2, p0, p1, p2 = _inertia_times(m, h, Io, i, V, i)  # momentum
        # force cross product V[i] x* (n, p): (w x n + v x p, w x p)
        w0, w1, w2 = V[i, 0], V[i, 1], V[i, 2]
        u0, u1, u2 = V[i, 3], V[i, 4], V[i, 5]
        F[i, 0] += w1 * n2 - w2 * n1
        F[i, 1] += w2 * n0 - w0 * n2
        F[i, 2] += w0 * n1 - w1 * n0
        F[i, 0] += u1 * p2 - u2 * p1
        F[i, 1] += u2 * p0 - u0 * p2
        F[i, 2] += u0 * p1 - u1 * p0
        F[i, 3] += w1 * p2 - w2 * p1
        F[i, 4] += w2 * p0 - w0 * p2
        F[i, 5] += w0 * p1 - w1 * p0
    for i in range(n - 1, -1, -1):
        out[i] = (
            S[i, 0] * F[i, 0] + S[i, 1] * F[i, 1] + S[i, 2] * F[i, 2] + S[i, 3] * F[i, 3]
            + S[i, 4] * F[i, 4] + S[i, 5] * F[i, 5]
        )
        parent = tree.parent[i]
        if parent >= 0:
            for k in range(6):
                F[parent, k] += F[i, k]


@_njit_inline
def _frame_kinematics(
    tree: KinematicTree,
    R: np.ndarray,
    p: np.ndarray,
    S: np.ndarray,
    p_out: np.ndarray,
    J_out: np.ndarray,
    with_jacobians: bool,
) -> None:
    """Frame origins p_out (nf, 3) [m] and, if asked, their linear Jacobians J_out (nf, 3, n)."""
    T = tree.frame_translation
    n = tree.parent.shape[0]
    for f in range(tree.frame_joint.shape[0]):
        j = tree.frame_joint[f]
        if j < 0:  # fixed to the world
            for k in range(3):
                p_out[f, k] = T[f, k]
        else:
            for k in range(3):
                p_out[f, k] = R[j, k, 0] * T[f, 0] + R[j, k, 1] * T[f, 1] + R[j, k, 2] * T[f, 2]
            for k in range(3):
                p_out[f, k] += p[j, k]
        if not with_jacobians:
            continue
        for k in range(3):
            for c in range(n):
                J_out[f, k, c] = 0.0
        while j >= 0:  # column j: velocity of the point p_out[f] for S[j], i.e. v + w x p
            for k in range(3):
                J_out[f, k, j] = S[j, 3 + k]
            J_out[f, 0, j] += S[j, 1] * p_out[f, 2] - S[j, 2] * p_out[f, 1]
            J_out[f, 1, j] += S[j, 2] * p_out[f, 0] - S[j, 0] * p_out[f, 2]
            J_out[f, 2, j] += S[j, 0] * p_out[f, 1] - S[j, 1] * p_out[f, 0]
            j = tree.parent[j]


@_njit_inline
def _kinematics_and_inertias(
    tree: KinematicTree, ws: RigidBodyWorkspace, q: np.ndarray, with_inertias: bool
) -> None:
    """One forward pass into ws: R, p, S and, if ``with_inertias``, h and I_o."""
    _forward_kinematics(tree, ws, q, ws.rotation, ws.position)
    _motion_subspaces(tree, ws.rotation, ws.position, ws.subspace)
    if with_inertias:
        _world_inertias(tree, ws)


# --- public kernels ---------------------------------------------------------------------------
# The one-shot kernels allocate a workspace per call (tests, setup); `rigid_body_terms_ws` uses a
# workspace it is given, and the plant's generated kernels are traced from it
# (`hydftc.plant.kernels`).


@_njit
def forward_kinematics(
    tree: KinematicTree, q: np.ndarray, R_out: np.ndarray, p_out: np.ndarray
) -> None:
    """World placement of every joint frame (after its joint motion).

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        R_out: Output, rotation of each joint frame in the world [-]. # (n, 3, 3)
        p_out: Output, origin of each joint frame in the world [m]. # (n, 3)
    """
    _forward_kinematics(tree, make_rigid_body_workspace(tree), q, R_out, p_out)


@_njit
def mass_matrix(tree: KinematicTree, q: np.ndarray, M_out: np.ndarray) -> None:
    """Joint-space mass matrix M(q) by CRBA (full symmetric matrix).

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        M_out: Output, mass matrix [kg m^2, kg m or kg]. # (n, n)
    """
    ws = make_rigid_body_workspace(tree)
    _kinematics_and_inertias(tree, ws, q, True)
    _crba(tree, ws, M_out)


@_njit
def bias_forces(tree: KinematicTree, q: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """Bias forces C(q, v) v + G(q) by RNEA with zero acceleration.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        v: Joint velocities [rad/s or m/s]. # (n,)
        out: Output, generalized bias forces [N m or N]. # (n,)
    """
    ws = make_rigid_body_workspace(tree)
    _kinematics_and_inertias(tree, ws, q, True)
    _rnea_zero_acceleration(tree, ws, v, out)


@_njit
def gravity_forces(tree: KinematicTree, q: np.ndarray, out: np.ndarray) -> None:
    """Generalized gravity forces G(q).

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        out: Output, generalized gravity forces [N m or N]. # (n,)
    """
    ws = make_rigid_body_workspace(tree)
    _kinematics_and_inertias(tree, ws, q, True)
    _rnea_zero_acceleration(tree, ws, np.zeros(tree.parent.shape[0]), out)


@_njit
def frame_positions(tree: KinematicTree, q: np.ndarray, out: np.ndarray) -> None:
    """World positions of the exported frames' origins.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        out: Output, frame origins in the world [m]. # (nf, 3)
    """
    ws = make_rigid_body_workspace(tree)
    _kinematics_and_inertias(tree, ws, q, False)
    _frame_kinematics(tree, ws.rotation, ws.position, ws.subspace, out, np.empty((0, 3, 0)), False)


@_njit
def frame_linear_jacobians(tree: KinematicTree, q: np.ndarray, out: np.ndarray) -> None:
    """World-aligned linear Jacobians d p_frame / d q of the exported frames' origins.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        out: Output, Jacobians [m/rad or -]. # (nf, 3, n)
    """
    ws = make_rigid_body_workspace(tree)
    _kinematics_and_inertias(tree, ws, q, False)
    positions = np.empty((tree.frame_joint.shape[0], 3))
    _frame_kinematics(tree, ws.rotation, ws.position, ws.subspace, positions, out, True)


@_njit_inline
def rigid_body_terms_ws(
    tree: KinematicTree,
    ws: RigidBodyWorkspace,
    q: np.ndarray,
    v: np.ndarray,
    M_out: np.ndarray,
    b_out: np.ndarray,
    frame_p_out: np.ndarray,
    frame_J_out: np.ndarray,
) -> None:
    """`rigid_body_terms` without allocation: intermediates go to a preallocated workspace.

    Inlined (numba IR) into its callers, which then pass no tree or workspace by value.

    Args:
        tree: Kinematic tree.
        ws: Workspace from `make_rigid_body_workspace(tree)`; overwritten.
        q: Joint positions [rad or m]. # (n,)
        v: Joint velocities [rad/s or m/s]. # (n,)
        M_out: Output, mass matrix M(q) [kg m^2, kg m or kg]. # (n, n)
        b_out: Output, bias forces C(q, v) v + G(q) [N m or N]. # (n,)
        frame_p_out: Output, frame origins in the world [m]. # (nf, 3)
        frame_J_out: Output, frame linear Jacobians [m/rad or -]. # (nf, 3, n)
    """
    _kinematics_and_inertias(tree, ws, q, True)
    _crba(tree, ws, M_out)
    _rnea_zero_acceleration(tree, ws, v, b_out)
    _frame_kinematics(
        tree, ws.rotation, ws.position, ws.subspace, frame_p_out, frame_J_out, True
    )


@_njit
def rigid_body_terms(
    tree: KinematicTree,
    q: np.ndarray,
    v: np.ndarray,
    M_out: np.ndarray,
    b_out: np.ndarray,
    frame_p_out: np.ndarray,
    frame_J_out: np.ndarray,
) -> None:
    """All rigid-body terms the plant needs, from one forward-kinematics pass.

    Allocates a workspace per call; `rigid_body_terms_ws` does not.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        v: Joint velocities [rad/s or m/s]. # (n,)
        M_out: Output, mass matrix M(q) [kg m^2, kg m or kg]. # (n, n)
        b_out: Output, bias forces C(q, v) v + G(q) [N m or N]. # (n,)
        frame_p_out: Output, frame origins in the world [m]. # (nf, 3)
        frame_J_out: Output, frame linear Jacobians [m/rad or -]. # (nf, 3, n)
    """
    rigid_body_terms_ws(
        tree, make_rigid_body_workspace(tree), q, v, M_out, b_out, frame_p_out, frame_J_out
    )
