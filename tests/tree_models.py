"""Small URDF models and a comparison with Pinocchio for the kinematic-tree tests.

Shared by test_model_tree.py (the export) and test_model_tree_dynamics.py (the kernels);
importable: tests/ is on sys.path.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hydftc.model import tree_dynamics as td
from hydftc.model.tree import coordinates, export_tree

RTOL = 1e-10  # relative agreement with Pinocchio
ATOL_FACTOR = 1e-12  # absolute floor, times the largest reference entry
N_STATES = 20  # random states per model
Q_RANGE = np.pi  # joint positions drawn in [-Q_RANGE, Q_RANGE] [rad or m]
TURNS = 3.0  # a continuous joint's angle is drawn in [-TURNS Q_RANGE, TURNS Q_RANGE] [rad]
V_SCALE = 2.0  # standard deviation of joint velocities [rad/s or m/s]


# --- URDF models ------------------------------------------------------------------------------


def _inertial(mass: float, xyz: str, rpy: str, diag: tuple[float, float, float]) -> str:
    ixx, iyy, izz = diag
    return (
        f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0.001" ixz="-0.002" iyz="0.0015"/>'
        "</inertial>"
    )


def _link(name: str, mass: float | None = None, xyz: str = "0 0 0", rpy: str = "0 0 0") -> str:
    if mass is None:
        return f'<link name="{name}"/>'
    return f'<link name="{name}">{_inertial(mass, xyz, rpy, (0.02, 0.03, 0.04))}</link>'


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, rpy: str, axis: str) -> str:
    limit = '<limit lower="-3" upper="3" effort="100" velocity="10"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def _robot(name: str, *elements: str) -> str:
    return f'<?xml version="1.0"?><robot name="{name}">{"".join(elements)}</robot>'


PLANAR3_URDF = _robot(
    "planar3",
    _link("base_link", 5.0, "0 0 0.05"),
    _link("base_pivot"),
    _joint(
        "base_pivot_joint", "fixed", "base_link", "base_pivot", "0.1 -0.05 0.2", "0 0.3 0", "1 0 0"
    ),
    _link("link1", 2.0, "0.3 0.01 -0.02", "0.1 0.2 0.3"),
    _joint("j1", "revolute", "base_link", "link1", "0 0 0.5", "0.1 -0.2 0.3", "0 0 1"),
    _link("rod_mount"),
    _joint("rod_mount_joint", "fixed", "link1", "rod_mount", "0.2 0.03 0", "0 0 0.5", "1 0 0"),
    _link("link2", 1.5, "0.25 -0.01 0.03", "-0.2 0.1 0"),
    _joint("j2", "revolute", "link1", "link2", "0.6 0 0", "0 0 0.4", "0 0 1"),
    _link("link3", 0.8, "0.15 0.02 0", "0 0 0.7"),
    _joint("j3", "revolute", "link2", "link3", "0.5 0.02 -0.01", "0.05 0 -0.3", "0 0 1"),
    _link("tool"),
    _joint("tool_joint", "fixed", "link3", "tool", "0.3 0 0.01", "0 0.2 0", "1 0 0"),
)
PLANAR3_FRAMES = ("tool", "base_pivot", "rod_mount", "link2", "base_link", "universe")

BRANCHING_URDF = _robot(
    "branching",
    _link("base_link", 3.0),
    _link("trunk", 2.0, "0.05 0.1 0.2", "0.3 0 0"),
    _joint("j_trunk", "revolute", "base_link", "trunk", "0 0 0.3", "0 0 0.2", "0 0 1"),
    _link("left", 1.0, "0.2 0 0", "0 0.1 0"),
    _joint("j_left", "revolute", "trunk", "left", "0 0.2 0.4", "0.3 0 0", "0 1 0"),
    _link("left_tip", 0.5, "0.1 0.01 0"),
    _joint("j_left_tip", "revolute", "left", "left_tip", "0.4 0 0", "0 0 0", "1 0 0"),
    _link("right", 1.2, "0.2 0 0.05", "0 0 0.4"),
    _joint("j_right", "revolute", "trunk", "right", "0 -0.2 0.4", "-0.3 0.1 0", "0 1 0"),
    _link("left_foot"),
    _joint("left_foot_joint", "fixed", "left_tip", "left_foot", "0.2 0 -0.05", "0 0 0", "1 0 0"),
    _link("right_foot"),
    _joint("right_foot_joint", "fixed", "right", "right_foot", "0.35 0.01 0", "0 0.1 0", "1 0 0"),
)
BRANCHING_FRAMES = ("left_foot", "right_foot", "trunk", "base_link")

# Unaligned revolute axis, aligned and unaligned prismatic joints.
MIXED_URDF = _robot(
    "mixed",
    _link("base_link", 3.0),
    _link("l1", 2.0, "0.1 0.05 0.2", "0.3 0 0"),
    _joint("r_unaligned", "revolute", "base_link", "l1", "0 0 0.3", "0 0 0.2", "0.3 0.5 0.8"),
    _link("l2", 1.0, "0.2 0 0", "0 0.1 0"),
    _joint("p_x", "prismatic", "l1", "l2", "0 0.2 0.4", "0.3 0 0", "1 0 0"),
    _link("l3", 0.7, "0.1 0.01 0"),
    _joint("p_unaligned", "prismatic", "l2", "l3", "0.4 0 0", "0 0.4 0", "0.2 -0.4 0.9"),
    _link("l4", 0.4, "0.1 0.02 0"),
    _joint("r_negative", "revolute", "l3", "l4", "0.2 0 0.1", "0 0 0.3", "0 0 -1"),
    _link("tip"),
    _joint("tip_joint", "fixed", "l4", "tip", "0.25 0 0", "0 0 0", "1 0 0"),
)
MIXED_FRAMES = ("tip", "l2", "base_link")

# Continuous joints: aligned (RUBZ) on planar3's j1, unaligned and negative in mixed.
CONTINUOUS_URDF = PLANAR3_URDF.replace('name="j1" type="revolute"', 'name="j1" type="continuous"')
MIXED_CONTINUOUS_URDF = MIXED_URDF.replace(
    'name="r_unaligned" type="revolute"', 'name="r_unaligned" type="continuous"').replace(
    'name="r_negative" type="revolute"', 'name="r_negative" type="continuous"')


def _sample_manipulator() -> tuple[pin.Model, tuple[str, ...]]:
    model = pin.buildSampleModelManipulator()
    if any(joint.nq != 1 or joint.nv != 1 for joint in list(model.joints)[1:]):
        pytest.skip("buildSampleModelManipulator() has a joint with nq != 1")
    return model, ("effector_body", "elbow_body", "universe")


MODELS = {
    "sample_manipulator": _sample_manipulator,
    "planar3": lambda: (pin.buildModelFromXML(PLANAR3_URDF), PLANAR3_FRAMES),
    "branching": lambda: (pin.buildModelFromXML(BRANCHING_URDF), BRANCHING_FRAMES),
    "mixed": lambda: (pin.buildModelFromXML(MIXED_URDF), MIXED_FRAMES),
    "continuous": lambda: (pin.buildModelFromXML(CONTINUOUS_URDF), PLANAR3_FRAMES),
    "mixed_continuous": lambda: (pin.buildModelFromXML(MIXED_CONTINUOUS_URDF), MIXED_FRAMES),
}


# --- reusable comparison ----------------------------------------------------------------------


def assert_close(actual: np.ndarray, reference: np.ndarray, what: str) -> float:
    """Assert agreement to RTOL; return the worst |error| / (RTOL |ref| + atol) ratio."""
    atol = ATOL_FACTOR * max(float(np.abs(reference).max(initial=0.0)), 1.0)
    np.testing.assert_allclose(actual, reference, rtol=RTOL, atol=atol, err_msg=what)
    return float((np.abs(actual - reference) / (RTOL * np.abs(reference) + atol)).max(initial=0.0))


def assert_tree_matches_pinocchio(
    model: pin.Model, frame_names: tuple[str, ...] | list[str], rng: np.random.Generator
) -> dict[str, float]:
    """Compare every kernel with Pinocchio on N_STATES random states.

    Returns the worst relative error max(|actual - ref|) / max(|ref|) per quantity. Pinocchio
    gets the (cos, sin) configuration of a continuous joint's angle, drawn beyond +-pi.
    """
    tree = export_tree(model, frame_names)
    coords = coordinates(model)
    turns = np.where(coords.continuous, TURNS, 1.0)  # (n,)
    data = model.createData()
    n, nf = model.nv, len(frame_names)
    frame_ids = [model.getFrameId(name) for name in frame_names]
    M, b, g = np.empty((n, n)), np.empty(n), np.empty(n)
    P, J = np.empty((nf, 3)), np.empty((nf, 3, n))
    Mf, bf, Pf, Jf = np.empty((n, n)), np.empty(n), np.empty((nf, 3)), np.empty((nf, 3, n))
    R, p = np.empty((n, 3, 3)), np.empty((n, 3))
    worst: dict[str, float] = {}
    for _ in range(N_STATES):
        q = rng.uniform(-Q_RANGE, Q_RANGE, n) * turns
        v = rng.normal(0.0, V_SCALE, n)
        config = coords.configuration(q)  # (nq,)
        M_ref = pin.crba(model, data, config).copy()
        M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
        b_ref = pin.rnea(model, data, config, v, np.zeros(n)).copy()
        g_ref = pin.computeGeneralizedGravity(model, data, config).copy()
        pin.framesForwardKinematics(model, data, config)
        pin.computeJointJacobians(model, data, config)
        P_ref = np.array([data.oMf[fid].translation for fid in frame_ids])
        J_ref = np.array(
            [
                pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
                for fid in frame_ids
            ]
        )
        R_ref = np.array([data.oMi[i].rotation for i in range(1, n + 1)])
        p_ref = np.array([data.oMi[i].translation for i in range(1, n + 1)])

        td.forward_kinematics(tree, q, R, p)
        td.mass_matrix(tree, q, M)
        td.bias_forces(tree, q, v, b)
        td.gravity_forces(tree, q, g)
        td.frame_positions(tree, q, P)
        td.frame_linear_jacobians(tree, q, J)
        td.rigid_body_terms(tree, q, v, Mf, bf, Pf, Jf)
        for what, actual, reference in (
            ("R", R, R_ref),
            ("p", p, p_ref),
            ("M", M, M_ref),
            ("b", b, b_ref),
            ("G", g, g_ref),
            ("frame_p", P, P_ref),
            ("frame_J", J, J_ref),
            ("fused_M", Mf, M_ref),
            ("fused_b", bf, b_ref),
            ("fused_frame_p", Pf, P_ref),
            ("fused_frame_J", Jf, J_ref),
        ):
            assert_close(actual, reference, what)
            scale = max(float(np.abs(reference).max(initial=0.0)), 1e-300)
            error = float(np.abs(actual - reference).max(initial=0.0)) / scale
            worst[what] = max(worst.get(what, 0.0), error)
    return worst
