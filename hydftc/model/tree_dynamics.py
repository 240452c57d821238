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

import numba
import numpy as np

from hydftc.model.tree import JOINT_REVOLUTE, KinematicTree

__all__ = [
    "bias_forces",
    "forward_kinematics",
    "frame_linear_jacobians",
    "frame_positions",
    "gravity_forces",
    "mass_matrix",
    "rigid_body_terms",
]

_njit = numba.njit(cache=True)
# Helpers and passes are inlined (numba IR) into the public kernels: a non-inlined call passes the
# whole `KinematicTree` by value and reference-counts each of its arrays (~0.2 us per call, measured
# at n = 3), and array-view arguments of small helpers cost another ~20 %. Costs compile time only.
_njit_inline = numba.njit(cache=True, inline="always")


# --- 3-vector and 6-vector helpers ------------------------------------------------------------


@_njit_inline
def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Write a x b into out, for 3-vectors (out may alias a or b)."""
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    z = a[0] * b[1] - a[1] * b[0]
    out[0] = x
    out[1] = y
    out[2] = z


@_njit_inline
def _add_cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Add a x b to out, for 3-vectors (out must not alias a or b)."""
    out[0] += a[1] * b[2] - a[2] * b[1]
    out[1] += a[2] * b[0] - a[0] * b[2]
    out[2] += a[0] * b[1] - a[1] * b[0]


@_njit_inline
def _matvec(A: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """Write A x into out, for a 3x3 matrix (out must not alias x)."""
    for r in range(3):
        out[r] = A[r, 0] * x[0] + A[r, 1] * x[1] + A[r, 2] * x[2]


@_njit_inline
def _matmul(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> None:
    """Write A B into out, for 3x3 matrices (out must not alias A or B)."""
    for r in range(3):
        for c in range(3):
            out[r, c] = A[r, 0] * B[0, c] + A[r, 1] * B[1, c] + A[r, 2] * B[2, c]


@_njit_inline
def _dot6(a: np.ndarray, b: np.ndarray) -> float:
    """Pairing of a motion and a force 6-vector [W or J]."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]


@_njit_inline
def _axis_rotation(axis: np.ndarray, angle: float, out: np.ndarray) -> None:
    """Write the rotation by ``angle`` [rad] about the unit ``axis`` into out (Rodrigues)."""
    c = np.cos(angle)
    s = np.sin(angle)
    t = 1.0 - c
    x, y, z = axis[0], axis[1], axis[2]
    out[0, 0] = c + t * x * x
    out[0, 1] = t * x * y - s * z
    out[0, 2] = t * x * z + s * y
    out[1, 0] = t * x * y + s * z
    out[1, 1] = c + t * y * y
    out[1, 2] = t * y * z - s * x
    out[2, 0] = t * x * z - s * y
    out[2, 1] = t * y * z + s * x
    out[2, 2] = c + t * z * z


@_njit_inline
def _apply_inertia(
    m: float, h: np.ndarray, Io: np.ndarray, mv: np.ndarray, out: np.ndarray
) -> None:
    """Write inertia (m, h, Io) times motion mv = (w, v) into out: (Io w + h x v, m v - h x w)."""
    _matvec(Io, mv[:3], out[:3])
    _add_cross(h, mv[3:], out[:3])
    _cross(mv[:3], h, out[3:])
    for k in range(3):
        out[3 + k] += m * mv[3 + k]


@_njit_inline
def _motion_cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Write the motion cross product a x b into out: (wa x wb, wa x vb + va x wb)."""
    _cross(a[:3], b[:3], out[:3])
    _cross(a[:3], b[3:], out[3:])
    _add_cross(a[3:], b[:3], out[3:])


@_njit_inline
def _add_force_cross(mv: np.ndarray, f: np.ndarray, out: np.ndarray) -> None:
    """Add mv x* f to out, for a motion mv = (w, v), a force f = (n, f): (w x n + v x f, w x f)."""
    _add_cross(mv[:3], f[:3], out[:3])
    _add_cross(mv[3:], f[3:], out[:3])
    _add_cross(mv[:3], f[3:], out[3:])


# --- passes over the tree ---------------------------------------------------------------------


@_njit_inline
def _forward_kinematics(
    tree: KinematicTree, q: np.ndarray, R_out: np.ndarray, p_out: np.ndarray
) -> None:
    """Write the world rotation R_out (n, 3, 3) and origin p_out (n, 3) of each joint frame."""
    R_joint = np.empty((3, 3))
    R_local = np.empty((3, 3))
    p_local = np.empty(3)
    for i in range(tree.parent.shape[0]):
        placement = tree.placement_rotation[i]
        if tree.joint_kind[i] == JOINT_REVOLUTE:
            _axis_rotation(tree.axis[i], q[i], R_joint)
            _matmul(placement, R_joint, R_local)
            for k in range(3):
                p_local[k] = tree.placement_translation[i, k]
        else:
            R_local[:, :] = placement
            _matvec(placement, tree.axis[i], p_local)
            for k in range(3):
                p_local[k] = tree.placement_translation[i, k] + q[i] * p_local[k]
        parent = tree.parent[i]
        if parent < 0:
            R_out[i] = R_local
            p_out[i] = p_local
        else:
            _matmul(R_out[parent], R_local, R_out[i])
            _matvec(R_out[parent], p_local, p_out[i])
            for k in range(3):
                p_out[i, k] += p_out[parent, k]


@_njit_inline
def _motion_subspaces(tree: KinematicTree, R: np.ndarray, p: np.ndarray, S_out: np.ndarray) -> None:
    """Write each joint's world motion subspace, (z, p x z) or (0, z), into S_out (n, 6)."""
    for i in range(tree.parent.shape[0]):
        if tree.joint_kind[i] == JOINT_REVOLUTE:
            _matvec(R[i], tree.axis[i], S_out[i, :3])
            _cross(p[i], S_out[i, :3], S_out[i, 3:])
        else:
            S_out[i, :3] = 0.0
            _matvec(R[i], tree.axis[i], S_out[i, 3:])


@_njit_inline
def _world_inertias(
    tree: KinematicTree, R: np.ndarray, p: np.ndarray, h_out: np.ndarray, Io_out: np.ndarray
) -> None:
    """Spatial inertia of each body at the world origin: h_out (n, 3) [kg m], Io_out (n, 3, 3)."""
    c = np.empty(3)
    RI = np.empty((3, 3))
    for i in range(tree.parent.shape[0]):
        m = tree.mass[i]
        _matvec(R[i], tree.com[i], c)
        for k in range(3):
            c[k] += p[i, k]
            h_out[i, k] = m * c[k]
        _matmul(R[i], tree.inertia_com[i], RI)
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for r in range(3):
            for s in range(3):
                rotated = RI[r, 0] * R[i, s, 0] + RI[r, 1] * R[i, s, 1] + RI[r, 2] * R[i, s, 2]
                Io_out[i, r, s] = rotated - m * c[r] * c[s] + (m * cc if r == s else 0.0)


@_njit_inline
def _crba(
    tree: KinematicTree, S: np.ndarray, h: np.ndarray, Io: np.ndarray, M_out: np.ndarray
) -> None:
    """Composite-rigid-body algorithm: write M(q) (full, with armature) into M_out (n, n)."""
    n = tree.parent.shape[0]
    m_c = tree.mass.copy()  # composite inertias of the subtrees # (n,)
    h_c = h.copy()  # (n, 3)
    Io_c = Io.copy()  # (n, 3, 3)
    for i in range(n - 1, -1, -1):  # children have larger indices than their parents
        parent = tree.parent[i]
        if parent >= 0:
            m_c[parent] += m_c[i]
            h_c[parent] += h_c[i]
            Io_c[parent] += Io_c[i]
    M_out[:, :] = 0.0
    force = np.empty(6)
    for j in range(n):
        _apply_inertia(m_c[j], h_c[j], Io_c[j], S[j], force)
        i = j
        while i >= 0:
            M_out[i, j] = _dot6(S[i], force)
            M_out[j, i] = M_out[i, j]
            i = tree.parent[i]
        M_out[j, j] += tree.armature[j]


@_njit_inline
def _rnea_zero_acceleration(
    tree: KinematicTree,
    S: np.ndarray,
    h: np.ndarray,
    Io: np.ndarray,
    v: np.ndarray,
    out: np.ndarray,
) -> None:
    """Recursive Newton-Euler with qdd = 0: write C(q, v) v + G(q) into out (n,)."""
    n = tree.parent.shape[0]
    V = np.empty((n, 6))  # body spatial velocities
    A = np.empty((n, 6))  # body spatial accelerations, base accelerating at -gravity
    F = np.empty((n, 6))  # body forces, then subtree forces
    tmp = np.empty(6)
    for i in range(n):
        parent = tree.parent[i]
        if parent < 0:
            V[i] = 0.0
            A[i, :3] = 0.0
            for k in range(3):
                A[i, 3 + k] = -tree.gravity[k]
        else:
            V[i] = V[parent]
            A[i] = A[parent]
        for k in range(6):
            V[i, k] += S[i, k] * v[i]
        _motion_cross(V[i], S[i], tmp)
        for k in range(6):
            A[i, k] += tmp[k] * v[i]
        _apply_inertia(tree.mass[i], h[i], Io[i], A[i], F[i])
        _apply_inertia(tree.mass[i], h[i], Io[i], V[i], tmp)  # momentum
        _add_force_cross(V[i], tmp, F[i])
    for i in range(n - 1, -1, -1):
        out[i] = _dot6(S[i], F[i])
        parent = tree.parent[i]
        if parent >= 0:
            F[parent] += F[i]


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
    for f in range(tree.frame_joint.shape[0]):
        j = tree.frame_joint[f]
        if j < 0:  # fixed to the world
            p_out[f] = tree.frame_translation[f]
        else:
            _matvec(R[j], tree.frame_translation[f], p_out[f])
            for k in range(3):
                p_out[f, k] += p[j, k]
        if not with_jacobians:
            continue
        J_out[f] = 0.0
        while j >= 0:  # column j: velocity of the point p_out[f] for S[j], i.e. v + w x p
            for k in range(3):
                J_out[f, k, j] = S[j, 3 + k]
            J_out[f, 0, j] += S[j, 1] * p_out[f, 2] - S[j, 2] * p_out[f, 1]
            J_out[f, 1, j] += S[j, 2] * p_out[f, 0] - S[j, 0] * p_out[f, 2]
            J_out[f, 2, j] += S[j, 0] * p_out[f, 1] - S[j, 1] * p_out[f, 0]
            j = tree.parent[j]


@_njit_inline
def _kinematics_and_inertias(
    tree: KinematicTree, q: np.ndarray, with_inertias: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One forward pass: (R, p, S, h, Io); h and Io are left empty unless ``with_inertias``."""
    n = tree.parent.shape[0]
    R = np.empty((n, 3, 3))
    p = np.empty((n, 3))
    S = np.empty((n, 6))
    h = np.empty((n, 3))
    Io = np.empty((n, 3, 3))
    _forward_kinematics(tree, q, R, p)
    _motion_subspaces(tree, R, p, S)
    if with_inertias:
        _world_inertias(tree, R, p, h, Io)
    return R, p, S, h, Io


# --- public kernels ---------------------------------------------------------------------------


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
    _forward_kinematics(tree, q, R_out, p_out)


@_njit
def mass_matrix(tree: KinematicTree, q: np.ndarray, M_out: np.ndarray) -> None:
    """Joint-space mass matrix M(q) by CRBA (full symmetric matrix).

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        M_out: Output, mass matrix [kg m^2, kg m or kg]. # (n, n)
    """
    _, _, S, h, Io = _kinematics_and_inertias(tree, q, True)
    _crba(tree, S, h, Io, M_out)


@_njit
def bias_forces(tree: KinematicTree, q: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """Bias forces C(q, v) v + G(q) by RNEA with zero acceleration.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        v: Joint velocities [rad/s or m/s]. # (n,)
        out: Output, generalized bias forces [N m or N]. # (n,)
    """
    _, _, S, h, Io = _kinematics_and_inertias(tree, q, True)
    _rnea_zero_acceleration(tree, S, h, Io, v, out)


@_njit
def gravity_forces(tree: KinematicTree, q: np.ndarray, out: np.ndarray) -> None:
    """Generalized gravity forces G(q).

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        out: Output, generalized gravity forces [N m or N]. # (n,)
    """
    _, _, S, h, Io = _kinematics_and_inertias(tree, q, True)
    _rnea_zero_acceleration(tree, S, h, Io, np.zeros(tree.parent.shape[0]), out)


@_njit
def frame_positions(tree: KinematicTree, q: np.ndarray, out: np.ndarray) -> None:
    """World positions of the exported frames' origins.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        out: Output, frame origins in the world [m]. # (nf, 3)
    """
    R, p, S, _, _ = _kinematics_and_inertias(tree, q, False)
    _frame_kinematics(tree, R, p, S, out, np.empty((0, 3, 0)), False)


@_njit
def frame_linear_jacobians(tree: KinematicTree, q: np.ndarray, out: np.ndarray) -> None:
    """World-aligned linear Jacobians d p_frame / d q of the exported frames' origins.

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        out: Output, Jacobians [m/rad or -]. # (nf, 3, n)
    """
    R, p, S, _, _ = _kinematics_and_inertias(tree, q, False)
    positions = np.empty((tree.frame_joint.shape[0], 3))
    _frame_kinematics(tree, R, p, S, positions, out, True)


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

    Args:
        tree: Kinematic tree.
        q: Joint positions [rad or m]. # (n,)
        v: Joint velocities [rad/s or m/s]. # (n,)
        M_out: Output, mass matrix M(q) [kg m^2, kg m or kg]. # (n, n)
        b_out: Output, bias forces C(q, v) v + G(q) [N m or N]. # (n,)
        frame_p_out: Output, frame origins in the world [m]. # (nf, 3)
        frame_J_out: Output, frame linear Jacobians [m/rad or -]. # (nf, 3, n)
    """
    R, p, S, h, Io = _kinematics_and_inertias(tree, q, True)
    _crba(tree, S, h, Io, M_out)
    _rnea_zero_acceleration(tree, S, h, Io, v, b_out)
    _frame_kinematics(tree, R, p, S, frame_p_out, frame_J_out, True)
