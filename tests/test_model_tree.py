"""The kinematic-tree export of `hydftc.model.tree` (layout, masses, joints) from Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from tree_models import (
    BRANCHING_FRAMES,
    BRANCHING_URDF,
    MIXED_CONTINUOUS_URDF,
    MIXED_FRAMES,
    MIXED_URDF,
    PLANAR3_URDF,
    assert_close,
)

from hydftc.core.errors import ModelError
from hydftc.model import tree_dynamics as td
from hydftc.model.tree import (
    JOINT_PRISMATIC,
    JOINT_REVOLUTE,
    coordinates,
    export_tree,
    scaled_masses,
    urdf_joint_type,
)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240611)


def test_export_layout() -> None:
    model = pin.buildModelFromXML(BRANCHING_URDF)
    tree = export_tree(model, BRANCHING_FRAMES)
    # joints: j_trunk, j_left, j_left_tip, j_right
    np.testing.assert_array_equal(tree.parent, [-1, 0, 1, 0])
    np.testing.assert_array_equal(tree.frame_joint, [2, 3, 0, -1])
    assert tree.parent.dtype == np.int64 and tree.mass.dtype == np.float64
    assert all(not array.flags.writeable for array in tree)
    mixed = export_tree(pin.buildModelFromXML(MIXED_URDF), MIXED_FRAMES)
    np.testing.assert_array_equal(
        mixed.joint_kind, [JOINT_REVOLUTE, JOINT_PRISMATIC, JOINT_PRISMATIC, JOINT_REVOLUTE]
    )
    np.testing.assert_allclose(np.linalg.norm(mixed.axis, axis=1), 1.0, rtol=1e-15)


def test_scaled_masses_match_scaled_pinocchio_model(rng: np.random.Generator) -> None:
    model = pin.buildModelFromXML(BRANCHING_URDF)
    scale = np.array([0.8, 1.1, 1.3, 0.5])
    scaled = model.copy()
    for i, s in enumerate(scale, start=1):
        inertia = scaled.inertias[i]
        scaled.inertias[i] = pin.Inertia(s * inertia.mass, inertia.lever, s * inertia.inertia)
    tree = scaled_masses(export_tree(model, BRANCHING_FRAMES), scale)
    q, v = rng.uniform(-1.0, 1.0, 4), rng.normal(size=4)
    M, b = np.empty((4, 4)), np.empty(4)
    td.mass_matrix(tree, q, M)
    td.bias_forces(tree, q, v, b)
    data = scaled.createData()
    M_ref = pin.crba(scaled, data, q)
    assert_close(M, np.triu(M_ref) + np.triu(M_ref, 1).T, "M")
    assert_close(b, pin.rnea(scaled, data, q, v, np.zeros(4)), "b")


def test_scaled_masses_rejects_bad_scale() -> None:
    tree = export_tree(pin.buildModelFromXML(PLANAR3_URDF), [])
    with pytest.raises(ModelError, match=r"shape \(2,\); need \(3,\)"):
        scaled_masses(tree, np.ones(2))
    with pytest.raises(ModelError, match="finite and >= 0"):
        scaled_masses(tree, np.array([1.0, -0.1, 1.0]))


def test_unknown_frame_is_named_with_suggestions() -> None:
    model = pin.buildModelFromXML(PLANAR3_URDF)
    with pytest.raises(ModelError, match=r"Unknown frame 'toool'.*universe.*Did you mean 'tool'"):
        export_tree(model, ["tool", "toool"])


def test_continuous_joints_are_exported_as_revolute() -> None:
    """Same tree as the revolute joints'; Pinocchio's configuration is (cos, sin) of the angle."""
    model = pin.buildModelFromXML(MIXED_CONTINUOUS_URDF)
    tree = export_tree(model, MIXED_FRAMES)
    revolute = export_tree(pin.buildModelFromXML(MIXED_URDF), MIXED_FRAMES)
    for name, array in tree._asdict().items():
        np.testing.assert_allclose(array, getattr(revolute, name), rtol=0, atol=1e-15,
                                   err_msg=name)
    coords = coordinates(model)
    np.testing.assert_array_equal(coords.continuous, [True, False, False, True])
    np.testing.assert_array_equal(coords.q_index, [0, 2, 3, 4])
    assert coords.lower[0] == -np.inf and coords.upper[3] == np.inf and coords.nq == 6
    np.testing.assert_array_equal(coords.configuration(np.zeros(4)), pin.neutral(model))
    q = np.array([-7.0, 0.1, -0.2, 4.0])  # [rad, m, m, rad]: beyond +-pi on both continuous
    np.testing.assert_allclose(coords.configuration(q),
                               pin.integrate(model, pin.neutral(model), q), rtol=0, atol=1e-14)


def test_joint_positions_invert_the_configuration() -> None:
    """Continuous joints come back wrapped to (-pi, pi]; the others as they were."""
    coords = coordinates(pin.buildModelFromXML(MIXED_CONTINUOUS_URDF))
    q = np.array([-7.0, 0.1, -0.2, 4.0])  # [rad, m, m, rad]
    wrapped = np.array([-7.0 + 2 * np.pi, 0.1, -0.2, 4.0 - 2 * np.pi])
    np.testing.assert_allclose(coords.joint_positions(coords.configuration(q)), wrapped,
                               rtol=0, atol=1e-14)


@pytest.mark.parametrize(
    ("kind", "match"),
    [
        ("floating", r"joint 'j2' is of type 'floating'"),
    ],
)
def test_unsupported_joint_is_rejected(kind: str, match: str) -> None:
    urdf = PLANAR3_URDF.replace('name="j2" type="revolute"', f'name="j2" type="{kind}"')
    with pytest.raises(ModelError, match=match):
        export_tree(pin.buildModelFromXML(urdf), ["tool"])


def test_floating_base_is_rejected() -> None:
    model = pin.buildModelFromXML(PLANAR3_URDF, pin.JointModelFreeFlyer())
    with pytest.raises(ModelError, match=r"joint 'root_joint' is of type 'floating' \(6 degrees"):
        export_tree(model, ["tool"])


@pytest.mark.parametrize(("joint", "word"), [
    (pin.JointModelRX(), "revolute"), (pin.JointModelRevoluteUnaligned(0.0, 0.6, 0.8), "revolute"),
    (pin.JointModelPZ(), "prismatic"), (pin.JointModelRUBY(), "continuous"),
    (pin.JointModelFreeFlyer(), "floating"), (pin.JointModelPlanar(), "planar"),
])
def test_errors_name_joints_by_their_urdf_type(joint, word):
    assert urdf_joint_type(joint) == word
