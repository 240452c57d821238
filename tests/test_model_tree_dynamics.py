"""The numba rigid-body kernels of `hydftc.model.tree_dynamics` against Pinocchio."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from tree_models import (
    MODELS,
    N_STATES,
    PLANAR3_FRAMES,
    PLANAR3_URDF,
    Q_RANGE,
    TURNS,
    V_SCALE,
    assert_close,
    assert_tree_matches_pinocchio,
)

from hydftc.model import tree_dynamics as td
from hydftc.model.tree import coordinates, export_tree

HYQ_LEG = Path(__file__).resolve().parents[1] / "robots" / "hyq_leg.urdf"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240611)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_kernels_match_pinocchio(name: str, rng: np.random.Generator) -> None:
    model, frames = MODELS[name]()
    assert_tree_matches_pinocchio(model, frames, rng)


def test_armature_is_on_the_mass_matrix_diagonal(rng: np.random.Generator) -> None:
    model = pin.buildModelFromXML(PLANAR3_URDF)
    model.armature = np.array([0.3, 0.2, 0.1])
    assert_tree_matches_pinocchio(model, PLANAR3_FRAMES, rng)


def test_world_frame_has_fixed_placement(rng: np.random.Generator) -> None:
    model = pin.buildModelFromXML(PLANAR3_URDF)
    tree = export_tree(model, ["base_pivot"])
    P, J = np.empty((1, 3)), np.empty((1, 3, 3))
    td.frame_linear_jacobians(tree, rng.uniform(-1.0, 1.0, 3), J)
    td.frame_positions(tree, rng.uniform(-1.0, 1.0, 3), P)
    np.testing.assert_allclose(P[0], [0.1, -0.05, 0.2], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(J, 0.0)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_workspace_kernel_matches_pinocchio_with_reused_workspace(
    name: str, rng: np.random.Generator
) -> None:
    """rigid_body_terms_ws (the hot path) leaves nothing stale in its workspace between calls."""
    model, frames = MODELS[name]()
    tree = export_tree(model, frames)
    data = model.createData()
    n, nf = model.nv, len(frames)
    frame_ids = [model.getFrameId(frame) for frame in frames]
    ws = td.make_rigid_body_workspace(tree)
    coords = coordinates(model)
    M, b, P, J = np.empty((n, n)), np.empty(n), np.empty((nf, 3)), np.empty((nf, 3, n))
    for _ in range(N_STATES):
        q = rng.uniform(-Q_RANGE, Q_RANGE, n) * np.where(coords.continuous, TURNS, 1.0)
        v = rng.normal(0.0, V_SCALE, n)
        td.rigid_body_terms_ws(tree, ws, q, v, M, b, P, J)
        config = coords.configuration(q)  # (nq,)
        M_ref = pin.crba(model, data, config).copy()
        assert_close(M, np.triu(M_ref) + np.triu(M_ref, 1).T, "ws_M")
        assert_close(b, pin.rnea(model, data, config, v, np.zeros(n)), "ws_b")
        pin.framesForwardKinematics(model, data, config)
        pin.computeJointJacobians(model, data, config)
        assert_close(P, np.array([data.oMf[f].translation for f in frame_ids]), "ws_frame_p")
        J_ref = [
            pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in frame_ids
        ]
        assert_close(J, np.array(J_ref).reshape(nf, 3, n), "ws_frame_J")


def _hyq_leg() -> tuple[pin.Model, list[str]]:
    """The packaged leg as Pinocchio reads the URDF itself, and every body frame of it."""
    model = pin.buildModelFromUrdf(str(HYQ_LEG))
    return model, [f.name for f in model.frames if f.type == pin.FrameType.BODY]


def test_hyq_leg_kernels_match_pinocchio(rng: np.random.Generator) -> None:
    model, frames = _hyq_leg()
    assert model.nv == 2 and len(frames) >= 3
    worst = assert_tree_matches_pinocchio(model, frames, rng)
    assert set(worst) >= {"M", "b", "G", "frame_p", "frame_J"}


def test_hyq_leg_inverse_dynamics_is_rnea(rng: np.random.Generator) -> None:
    """M(q) a + b(q, v) from the kernels is Pinocchio's rnea(q, v, a) at random accelerations."""
    model, frames = _hyq_leg()
    tree, data = export_tree(model, frames), model.createData()
    M, b = np.empty((2, 2)), np.empty(2)
    for _ in range(N_STATES):
        q, v, a = rng.uniform(-Q_RANGE, Q_RANGE, 2), rng.normal(0.0, V_SCALE, 2), rng.normal(size=2)
        td.mass_matrix(tree, q, M)
        td.bias_forces(tree, q, v, b)
        assert_close(M @ a + b, pin.rnea(model, data, q, v, a), "rnea")
        np.testing.assert_array_equal(M, M.T)
        assert np.all(np.linalg.eigvalsh(M) > 0.0)


def test_hyq_leg_gravity_is_the_bias_at_rest(rng: np.random.Generator) -> None:
    model, frames = _hyq_leg()
    tree = export_tree(model, frames)
    g, b = np.empty(2), np.empty(2)
    for _ in range(5):
        q = rng.uniform(-Q_RANGE, Q_RANGE, 2)
        td.gravity_forces(tree, q, g)
        td.bias_forces(tree, q, np.zeros(2), b)
        np.testing.assert_allclose(g, b, rtol=1e-13, atol=1e-13)
