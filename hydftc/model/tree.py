"""Export of a Pinocchio model's kinematic tree into plain arrays (`KinematicTree`).

Pinocchio stays the source of truth for the rigid-body model; this module copies what the numba
kernels of `hydftc.model.tree_dynamics` need into a `NamedTuple` of float64 / int64 arrays, which
numba types natively and caches on disk.

Indexing: our joint index ``i`` is the Pinocchio joint id minus one (Pinocchio's joint 0 is the
universe). Pinocchio orders joints so that ``parent[i] < i``; the kernels rely on that. Each joint
has exactly one coordinate in hydftc's q and one in v, so ``q[i]`` / ``v[i]`` belong to joint
``i`` (``i`` is also Pinocchio's velocity index ``idx_v``). A continuous joint's coordinate is its
unbounded angle theta [rad], where Pinocchio's configuration holds (cos theta, sin theta) (nq = 2,
nv = 1): the tree exports it as a revolute joint, whose kernels compute that cosine and sine from
the angle (docs/assumptions.md A80), and `Coordinates.configuration` maps hydftc's q to
Pinocchio's configuration wherever Pinocchio itself is called.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from hydftc.core.errors import ModelError

__all__ = ["CONTINUOUS_JOINTS", "JOINT_PRISMATIC", "JOINT_REVOLUTE", "Coordinates",
           "KinematicTree", "coordinates", "export_tree", "scaled_masses"]

JOINT_REVOLUTE = 0
"""`KinematicTree.joint_kind` of a revolute joint (``q`` is an angle [rad])."""

JOINT_PRISMATIC = 1
"""`KinematicTree.joint_kind` of a prismatic joint (``q`` is a displacement [m])."""

# Pinocchio joint model short names -> (kind, unit axis in the joint frame; None = read from model).
_SUPPORTED_JOINTS: dict[str, tuple[int, tuple[float, float, float] | None]] = {
    "JointModelRX": (JOINT_REVOLUTE, (1.0, 0.0, 0.0)),
    "JointModelRY": (JOINT_REVOLUTE, (0.0, 1.0, 0.0)),
    "JointModelRZ": (JOINT_REVOLUTE, (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnaligned": (JOINT_REVOLUTE, None),
    "JointModelPX": (JOINT_PRISMATIC, (1.0, 0.0, 0.0)),
    "JointModelPY": (JOINT_PRISMATIC, (0.0, 1.0, 0.0)),
    "JointModelPZ": (JOINT_PRISMATIC, (0.0, 0.0, 1.0)),
    "JointModelPrismaticUnaligned": (JOINT_PRISMATIC, None),
    "JointModelRUBX": (JOINT_REVOLUTE, (1.0, 0.0, 0.0)),
    "JointModelRUBY": (JOINT_REVOLUTE, (0.0, 1.0, 0.0)),
    "JointModelRUBZ": (JOINT_REVOLUTE, (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnboundedUnaligned": (JOINT_REVOLUTE, None),
}

CONTINUOUS_JOINTS = frozenset({"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
                               "JointModelRevoluteUnboundedUnaligned"})
"""Pinocchio's continuous (unbounded revolute) joints: configuration (cos, sin), nq = 2, nv = 1."""

_MAX_LISTED_NAMES = 8  # how many valid frame names an "unknown frame" message lists


class KinematicTree(NamedTuple):
    """A Pinocchio kinematic tree as arrays, for the numba kernels of `tree_dynamics`.

    ``n`` is the number of joints (= bodies = dofs), ``nf`` the number of exported frames. All
    arrays are C-contiguous and read-only; build trees with `export_tree` / `scaled_masses` only,
    so every tree has the same numba type (one compilation, one on-disk cache entry).

    Attributes:
        parent: Parent joint index of each joint, -1 for a joint attached to the world. # (n,) int64
        placement_rotation: Rotation of each joint frame (at q = 0) in its parent joint frame
            (Pinocchio ``model.jointPlacements[i + 1].rotation``) [-]. # (n, 3, 3)
        placement_translation: Origin of each joint frame in its parent joint frame [m]. # (n, 3)
        axis: Unit joint axis in the joint frame [-]. # (n, 3)
        joint_kind: `JOINT_REVOLUTE` (0) or `JOINT_PRISMATIC` (1). # (n,) int64
        mass: Mass of the body carried by each joint [kg]. # (n,)
        com: Centre of mass of each body in its joint frame [m]. # (n, 3)
        inertia_com: Rotational inertia of each body about its COM, joint-frame axes [kg m^2].
            # (n, 3, 3)
        armature: Rotor inertia added to the mass-matrix diagonal (Pinocchio ``model.armature``)
            [kg m^2 or kg]. # (n,)
        gravity: Gravity acceleration in the world frame [m/s^2]. # (3,)
        frame_joint: Joint index each exported frame is attached to; -1 for a frame fixed to the
            world (the universe / base link). # (nf,) int64
        frame_rotation: Frame orientation in its joint frame (in the world if frame_joint = -1)
            [-]. # (nf, 3, 3)
        frame_translation: Frame origin in its joint frame (in the world if frame_joint = -1)
            [m]. # (nf, 3)
    """

    parent: np.ndarray
    placement_rotation: np.ndarray
    placement_translation: np.ndarray
    axis: np.ndarray
    joint_kind: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia_com: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray
    frame_joint: np.ndarray
    frame_rotation: np.ndarray
    frame_translation: np.ndarray


def _frozen(array: np.ndarray, dtype: type) -> np.ndarray:
    """Return a C-contiguous, read-only copy of ``array`` with ``dtype``."""
    out: np.ndarray = np.array(array, dtype=dtype, order="C", copy=True)
    out.setflags(write=False)
    return out


def _build_tree(**fields: np.ndarray) -> KinematicTree:
    """Build a `KinematicTree` with the canonical dtypes, contiguity and read-only flags."""
    int_fields = {"parent", "joint_kind", "frame_joint"}
    return KinematicTree(
        **{
            name: _frozen(fields[name], np.int64 if name in int_fields else np.float64)
            for name in KinematicTree._fields
        }
    )


#: URDF's word for a Pinocchio joint model, by the prefix of its short name: errors speak URDF.
_URDF_JOINT_WORDS = (("JointModelRUB", "continuous"), ("JointModelRevoluteUnbounded", "continuous"),
                     ("JointModelR", "revolute"), ("JointModelPlanar", "planar"),
                     ("JointModelP", "prismatic"), ("JointModelFreeFlyer", "floating"),
                     ("JointModelSpherical", "spherical (not a URDF type)"),
                     ("JointModelComposite", "composite (not a URDF type)"))


def urdf_joint_type(joint: Any) -> str:
    """The URDF type of a Pinocchio joint model ("revolute", "prismatic", "continuous", ...)."""
    short = joint.shortname()
    return next((word for prefix, word in _URDF_JOINT_WORDS if short.startswith(prefix)), short)


def joint_kind_and_axis(model: pin.Model, joint_id: int) -> tuple[int, np.ndarray]:
    """Return the kind and unit axis of Pinocchio joint ``joint_id``, or raise `ModelError`."""
    joint = model.joints[joint_id]
    name = model.names[joint_id]
    kind_name = joint.shortname()
    nq = 2 if kind_name in CONTINUOUS_JOINTS else 1
    if kind_name not in _SUPPORTED_JOINTS or joint.nq != nq or joint.nv != 1:
        raise ModelError(
            f"joint '{name}' is of type '{urdf_joint_type(joint)}' ({joint.nv} degrees of "
            "freedom); allowed: 'revolute', 'continuous' or 'prismatic'"
        )
    kind, fixed_axis = _SUPPORTED_JOINTS[kind_name]
    axis = np.asarray(_unaligned_axis(model, joint_id) if fixed_axis is None else fixed_axis,
                      dtype=np.float64)
    norm = float(np.linalg.norm(axis))
    if not np.isfinite(norm) or norm == 0.0:
        raise ModelError(f"Joint '{name}' (Pinocchio id {joint_id}) has a zero or NaN axis {axis}.")
    return kind, axis / norm


def _unaligned_axis(model: pin.Model, joint_id: int) -> np.ndarray:
    """The axis of an unaligned joint (3,) [-], from its motion subspace where it has no ``axis``.

    Pinocchio 4.1 exposes no ``axis`` on a ``JointModelRevoluteUnboundedUnaligned``; the angular
    part of its (constant) motion subspace S is that axis.
    """
    joint = model.joints[joint_id].extract()
    if hasattr(joint, "axis"):
        return np.asarray(joint.axis)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    return np.asarray(data.joints[joint_id].S).reshape(6)[3:]


class Coordinates(NamedTuple):
    """Where hydftc's joint coordinates sit in Pinocchio's configuration, and their limits.

    hydftc keeps one coordinate per joint (n = nv): the angle [rad] or the displacement [m]; a
    continuous joint's angle theta is unbounded, and Pinocchio's configuration holds
    (cos theta, sin theta) at ``q_index[i]`` and ``q_index[i] + 1``.

    Attributes:
        names: Joint names in hydftc's q order. # (n,)
        q_index: Index of each joint's first entry in Pinocchio's configuration. # (n,) int64
        continuous: True for a continuous joint. # (n,) bool
        lower: Lower limits [rad] (prismatic: [m]); -inf on a continuous joint. # (n,)
        upper: Upper limits [rad] (prismatic: [m]); +inf on a continuous joint. # (n,)
        nq: Size of Pinocchio's configuration.
    """

    names: tuple[str, ...]
    q_index: np.ndarray
    continuous: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    nq: int

    def configuration(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration (nq,) of hydftc's coordinates q (n,) [rad or m]."""
        out = np.empty(self.nq)  # (nq,)
        plain = ~self.continuous
        out[self.q_index[plain]] = q[plain]
        angle = q[self.continuous]  # (k,) [rad]
        out[self.q_index[self.continuous]] = np.cos(angle)
        out[self.q_index[self.continuous] + 1] = np.sin(angle)
        return out

    def joint_positions(self, configuration: np.ndarray) -> np.ndarray:
        """The coordinates q (n,) of a Pinocchio configuration (nq,): `configuration` inverted.

        A continuous joint's angle is atan2(sin, cos), in (-pi, pi] [rad].
        """
        q = configuration[self.q_index].copy()  # (n,)
        turning = self.q_index[self.continuous]
        q[self.continuous] = np.arctan2(configuration[turning + 1], configuration[turning])
        return q


def coordinates(model: pin.Model) -> Coordinates:
    """The `Coordinates` of a model whose joints are all supported (`joint_kind_and_axis`).

    Raises:
        ModelError: If a joint is not supported (floating, planar, spherical, ...).
    """
    ids = range(1, model.njoints)
    for joint_id in ids:
        joint_kind_and_axis(model, joint_id)
    joints = [model.joints[joint_id] for joint_id in ids]
    continuous = np.array([joint.shortname() in CONTINUOUS_JOINTS for joint in joints], dtype=bool)
    q_index = np.array([joint.idx_q for joint in joints], dtype=np.int64)
    lower = np.where(continuous, -np.inf, model.lowerPositionLimit[q_index])
    upper = np.where(continuous, np.inf, model.upperPositionLimit[q_index])
    return Coordinates(tuple(model.names[1:]), q_index, continuous, lower, upper, int(model.nq))


def _frame_id(model: pin.Model, frame_name: str) -> int:
    """Return the Pinocchio id of frame ``frame_name``; raise `ModelError` listing valid names."""
    if model.existFrame(frame_name):
        return int(model.getFrameId(frame_name))
    names = [frame.name for frame in model.frames]
    close = difflib.get_close_matches(frame_name, names, n=3)
    hint = f" Did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    listed = ", ".join(names[:_MAX_LISTED_NAMES]) + (
        ", ..." if len(names) > _MAX_LISTED_NAMES else ""
    )
    raise ModelError(
        f"Unknown frame '{frame_name}' in model '{model.name}'; its {len(names)} frames: "
        f"{listed}.{hint}"
    )


def export_tree(model: pin.Model, frame_names: Sequence[str]) -> KinematicTree:
    """Export a Pinocchio model and some of its frames into a `KinematicTree`.

    Args:
        model: Pinocchio model whose joints all have nv = 1 (revolute, continuous or prismatic,
            aligned with an axis or not); a continuous joint is exported as a revolute one.
        frame_names: Names of the frames to export, in the order of the kernels' frame outputs.
            Frames on the universe (e.g. the fixed base link) are exported with frame_joint = -1.

    Returns:
        The tree, with read-only arrays.

    Raises:
        ModelError: If the model has no joint or an unsupported joint, or a frame name is unknown.
    """
    n = model.njoints - 1
    if n < 1:
        raise ModelError(
            f"Model '{model.name}' has no joint besides the universe; need at least 1."
        )
    kinds_axes = [joint_kind_and_axis(model, joint_id) for joint_id in range(1, n + 1)]
    if model.nv != n:
        raise ModelError(
            f"Model '{model.name}' has nv={model.nv} for {n} joints; need nv = n."
        )
    placements = [model.jointPlacements[joint_id] for joint_id in range(1, n + 1)]
    inertias = [model.inertias[joint_id] for joint_id in range(1, n + 1)]
    frames = [model.frames[_frame_id(model, name)] for name in frame_names]
    nf = len(frames)
    return _build_tree(
        parent=np.array([model.parents[joint_id] - 1 for joint_id in range(1, n + 1)]),
        placement_rotation=np.array([pl.rotation for pl in placements]).reshape(n, 3, 3),
        placement_translation=np.array([pl.translation for pl in placements]).reshape(n, 3),
        axis=np.array([axis for _, axis in kinds_axes]).reshape(n, 3),
        joint_kind=np.array([kind for kind, _ in kinds_axes]),
        mass=np.array([inertia.mass for inertia in inertias]),
        com=np.array([inertia.lever for inertia in inertias]).reshape(n, 3),
        inertia_com=np.array([inertia.inertia for inertia in inertias]).reshape(n, 3, 3),
        armature=np.array(model.armature, dtype=np.float64).reshape(n),
        gravity=np.array(model.gravity.linear).reshape(3),
        frame_joint=np.array([frame.parentJoint - 1 for frame in frames], dtype=np.int64),
        frame_rotation=np.array([frame.placement.rotation for frame in frames]).reshape(nf, 3, 3),
        frame_translation=np.array([frame.placement.translation for frame in frames]).reshape(
            nf, 3
        ),
    )


def scaled_masses(tree: KinematicTree, scale: np.ndarray) -> KinematicTree:
    """Return a copy of ``tree`` with each body's mass and rotational inertia scaled.

    The centres of mass, the kinematics and the armature are unchanged. Used to give a controller's
    model a parameter mismatch with respect to the plant.

    Args:
        tree: Tree to copy.
        scale: Non-negative factor per body [-]. # (n,)

    Returns:
        The scaled tree (read-only arrays).

    Raises:
        ModelError: If ``scale`` does not have shape (n,) or has a negative or non-finite entry.
    """
    n = tree.parent.shape[0]
    scale = np.asarray(scale, dtype=np.float64)
    if scale.shape != (n,):
        raise ModelError(f"Mass scale has shape {scale.shape}; need ({n},), one per body.")
    if not np.all(np.isfinite(scale)) or np.any(scale < 0.0):
        raise ModelError(f"Mass scale {scale.tolist()} must be finite and >= 0 [-].")
    fields = tree._asdict()
    fields["mass"] = tree.mass * scale
    fields["inertia_com"] = tree.inertia_com * scale[:, None, None]
    return _build_tree(**fields)
