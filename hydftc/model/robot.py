"""``load_robot(path) -> Robot``: a Pinocchio model with its hydraulic actuators.

The :class:`Robot` is the public rigid-body API of hydftc: mass matrix, Coriolis and gravity
vectors, actuator positions and the actuator Jacobians J_a = dc/dq (per actuator) and J_v (per
valve), frame kinematics. Everything is computed by Pinocchio from the URDF; nothing here assumes
a particular number of joints.

Words: an *actuator* is one ``<hydftc:actuator>`` of the file, a cylinder, a rotary actuator or
a motor (`Robot.all_actuators`, n_a of them); a *valve* drives one actuator, or several (a valve
group, `Robot.valve_groups`), and the controller sees one actuator per valve
(`Robot.valve_actuators`, n_v: the actuator itself, or its group's equivalent actuator).

An actuator's *position* c is its pin-to-pin length [m] for a cylinder (or a linkage-driven
one) and, for a rotary actuator or a motor, its joint angle measured from the middle of the
joint's range, c = q - q_mid [rad] (``ActuatorSpec`` holds that convention: mid_length 0,
stroke ends -+ span / 2). The compiled plant (`hydftc.actuators.parameters`) evaluates the
same c - mid_length as q - q_mid, storing q and mid_length = q_mid.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from hydftc.core.deprecation import warn_renamed
from hydftc.core.errors import HydftcError, ModelError
from hydftc.core.resources import ROBOTS, resolve
from hydftc.model.annotations import (
    DEFAULT_SUPPLY,
    ROTATING_KINDS,
    ActuatorSpec,
    JointInfo,
    LinkageSpec,
    parse_annotations,
    read_xml,
)
from hydftc.model.inertials import check_inertials
from hydftc.model.linkage import FourBar, check_four_bar, four_bar_from_frames, four_bar_length
from hydftc.model.local_minimum import local_minimum
from hydftc.model.structure import check_structure
from hydftc.model.tree import (
    CONTINUOUS_JOINTS,
    JOINT_REVOLUTE,
    Coordinates,
    coordinates,
    joint_kind_and_axis,
    urdf_joint_type,
)
from hydftc.model.urdfdom import build_model
from hydftc.model.valve_groups import ValveGroups, resolve_valves, valve_groups

LOADED_ROBOTS = 16
"""Robot files whose checked Robot a process keeps (`load_robot`)."""
RANGE_SAMPLES = 2001
"""Joint-range samples used to check each actuator's stroke and chamber volumes."""

MIN_LEVER_ARM = 1e-4
"""Smallest |dc/dq| [m] (rotary: dimensionless) accepted over the joint range (dead centre)."""

RANGE_GRID_POSES = 4000
"""Poses of the grid that checks an actuator spanning several joints (about 63 per joint for 2)."""

JACOBIAN_GRID_POSES = 2000
"""Poses of the grid over all joint ranges on which J_a^T must be invertible (robots with a
cylinder across joints only: otherwise J_a is diagonal and the lever check suffices)."""

MIN_JACOBIAN_RCOND = 1e-3
"""Smallest inverse condition number of the row-normalised J_a accepted (assumptions A70)."""

JACOBIAN_REFINE_STARTS = 4
"""Grid poses of least rcond from which a local search looks for a worse pose (A142)."""

FULL_TURN = (-math.pi, math.pi)
"""The range [rad] over which a continuous joint is sampled: one turn holds every pose."""


class StateShapeError(HydftcError, ValueError):
    """A joint-space input (q, v) has the wrong shape or is not finite."""


def _joint_infos(model: pin.Model, source: str) -> tuple[dict[str, JointInfo], Coordinates]:
    """Non-fixed joints by name, and their coordinates; only single-DOF joints are accepted.

    A revolute or prismatic joint needs finite limits with lower < upper; a continuous joint
    has none (its angle is unbounded).
    """
    try:
        coords = coordinates(model)
    except ModelError as err:
        bad = [j for j in range(1, model.njoints) if not _single_dof(model.joints[j])]
        if not bad:  # a supported type with a zero or NaN axis
            raise ModelError(f"{source}: {err}") from None
        jid = bad[0]
        joint = model.joints[jid]
        raise ModelError(
            f"{source}: joint '{model.names[jid]}' is of type '{urdf_joint_type(joint)}' "
            f"({joint.nv} degrees of freedom); allowed: revolute (with limits), continuous "
            "(driven by a motor) and prismatic joints"
        ) from None
    infos = {}
    for i, name in enumerate(coords.names):
        lo, hi = coords.lower[i], coords.upper[i]
        if not coords.continuous[i] and not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ModelError(
                f"{source}: joint '{name}': <limit lower={lo} upper={hi}> must be finite "
                "with lower < upper"
            )
        infos[name] = JointInfo(i, float(lo), float(hi), bool(coords.continuous[i]))
    return infos, coords


def _single_dof(joint) -> bool:
    """True for a joint hydftc supports: nv = 1 and nq = 1 (2 for a continuous joint)."""
    return joint.nv == 1 and joint.nq == (2 if joint.shortname() in CONTINUOUS_JOINTS else 1)


def _check_rotary_joint(model: pin.Model, spec: ActuatorSpec, source: str) -> None:
    """A rotary actuator (displacement in m^3/rad) or a linkage must drive a revolute joint."""
    jid = spec.joint_index + 1  # fixed base: joint id = q index + 1 for 1-DOF joints
    if joint_kind_and_axis(model, jid)[0] != JOINT_REVOLUTE:
        what, hint = f"of type {spec.kind}", "use type=\"cylinder\" for a prismatic one"
        if spec.linkage is not None:
            what, hint = "with a <hydftc:linkage>", "use <hydftc:pivots> for a prismatic one"
        raise ModelError(
            f"{source}: actuator '{spec.name}' {what} is on joint "
            f"'{model.names[jid]}', of type '{urdf_joint_type(model.joints[jid])}'; allowed: a "
            "revolute joint "
            f"({hint})"
        )


def chain_joints(model: pin.Model, body_a: int, body_b: int) -> tuple[int, ...]:
    """Joint ids on the tree path between two bodies (joint ids; 0 is the universe), sorted."""
    return tuple(sorted((set(model.supports[body_a]) ^ set(model.supports[body_b])) - {0}))


def _check_pivot_bodies(model: pin.Model, spec: ActuatorSpec, source: str) -> tuple[int, ...]:
    """A cylinder's joint must lie on the chain between its two pins' bodies.

    Returns:
        The q indices of the joints on that chain (those c depends on), sorted.
    """
    jid = spec.joint_index + 1  # fixed base: joint id = q index + 1 for 1-DOF joints
    frames = (spec.base_frame, spec.rod_frame)
    bodies = [model.frames[model.getFrameId(f)].parentJoint for f in frames]
    chain = chain_joints(model, *bodies)
    if jid not in chain:
        names = [model.names[body] for body in bodies]
        between = ", ".join(model.names[j] for j in chain) or "none"
        raise ModelError(
            f"{source}: <hydftc:pivots> of actuator '{spec.name}': frames "
            f"'{frames[0]}', '{frames[1]}' move with joints {names[0]}, {names[1]}; joint "
            f"'{spec.joint}' must lie on the chain between them (joints there: {between})"
        )
    turning = [model.names[j] for j in chain if model.joints[j].shortname() in CONTINUOUS_JOINTS]
    if turning:
        raise ModelError(
            f"{source}: <hydftc:pivots> of actuator '{spec.name}': the chain between frames "
            f"'{frames[0]}' and '{frames[1]}' crosses continuous joint '{turning[0]}'; allowed: "
            "joints with limits (a cylinder cannot follow a full turn)"
        )
    return tuple(j - 1 for j in chain)


class Robot:
    """A fixed-base manipulator with one hydraulic actuator per joint.

    The Robot owns one ``pin.Data`` per model and reuses it in every call: it is cheap but NOT
    thread-safe (use one Robot per thread). Arrays it exposes are read-only.

    Attributes:
        path: The URDF file.
        name: Robot name (URDF ``<robot name>``).
        model: The Pinocchio model (do not modify).
        n: Number of joints (= nv; = nq unless a joint is continuous).
        joint_names: Joint names in q order.
        continuous: True for a continuous joint (unbounded angle, no limits) (n,) [bool].
        q_min: Lower joint limits (n,) [rad] (prismatic: [m]); -inf on a continuous joint.
        q_max: Upper joint limits (n,) [rad] (prismatic: [m]); +inf on a continuous joint.
        range_min: Lower end of the range sampled by the load-time checks and drawn by the
            calibration (n,): q_min, -pi on a continuous joint [rad].
        range_max: Upper end of that range (n,): q_max, +pi on a continuous joint [rad].
        joint_damping: Joint viscous friction from ``<dynamics damping>`` (n,) [N m s/rad].
        joint_coulomb: Joint Coulomb friction from ``<dynamics friction>`` (n,) [N m].
        all_actuators: Every actuator of the file (cylinders, rotary actuators, motors), ordered
            by joint index (n_a,): what the plant's pins, chambers and end stops are.
        valve_actuators: One ActuatorSpec per valve, ordered by joint index (n_v >= n,): an
            actuator with a valve of its own, or the equivalent actuator of a valve group
            (`hydftc.model.valve_groups`); what the controller, the faults and the records see.
        valve_groups: The valves and the actuators each drives, with their weights.
        four_bars: Per actuator of `all_actuators` (n_a,), the `FourBar` of a linkage-driven
            cylinder, else None.

    Deprecated (0.2.0, removed in 0.3.0): ``cylinders`` (`all_actuators`), ``actuators``
    (`valve_actuators`), ``valves`` (`valve_groups`), ``cylinder_lengths`` (`valve_positions`),
    ``actuator_jacobian`` (`valve_jacobian`), ``member_lengths`` (`all_actuator_positions`),
    ``member_jacobian`` (`all_actuator_jacobian`).
        end_effector: Name of the end-effector frame.
        supply_sensors: The supplies with a supply-pressure sensor (``<hydftc:supply_sensor>``;
            empty: none, as on the paper's leg).
    """

    def __init__(self, path: Path) -> None:
        """Load and check a URDF with its hydftc annotation (see :func:`load_robot`)."""
        self.path = Path(path)
        source = self.path.name
        root = read_xml(self.path)
        check_structure(root, source)
        check_inertials(root, source)
        self.model = build_model(self.path)
        self.name = root.get("name", self.model.name)
        infos, self._coordinates = _joint_infos(self.model, source)
        frames = [f.name for f in self.model.frames]
        annotations = parse_annotations(root, source, infos, frames)
        self.all_actuators: tuple[ActuatorSpec, ...] = resolve_valves(annotations.actuators,
                                                                      source)
        self.valve_groups: ValveGroups = valve_groups(self.all_actuators)
        self.valve_actuators: tuple[ActuatorSpec, ...] = self.valve_groups.valves
        self.end_effector: str = annotations.end_effector
        self.supply_sensors: tuple[str, ...] = annotations.supply_sensors
        self.n: int = self.model.nv
        self.joint_names: tuple[str, ...] = self._coordinates.names
        self.continuous = _readonly(self._coordinates.continuous, bool)  # (n,)
        self.q_min = _readonly(self._coordinates.lower)  # (n,)
        self.q_max = _readonly(self._coordinates.upper)  # (n,)
        self.range_min = _readonly(np.where(self.continuous, FULL_TURN[0], self.q_min))  # (n,)
        self.range_max = _readonly(np.where(self.continuous, FULL_TURN[1], self.q_max))  # (n,)
        self.joint_damping = _readonly(self.model.damping)  # (n,)
        self.joint_coulomb = _readonly(self.model.friction)  # (n,)
        self._data = self.model.createData()
        self._model0 = self.model.copy()  # same model without gravity: rnea(q, v, 0) = C(q, v) v
        self._model0.gravity.linear[:] = 0.0
        self._data0 = self._model0.createData()
        self._q_mid = _readonly(0.5 * (self.range_min + self.range_max))  # (n,)
        self._pivot_ids = self._resolve_pivots(source)
        self._check_ranges(source)
        self._check_mass_matrix(source)

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, n={self.n}, path={str(self.path)!r})"

    def copy(self) -> Robot:
        """An independent Robot of the same file: its own Pinocchio models and data.

        The load-time checks are not repeated; everything else the two share is read-only.
        """
        twin = copy.copy(self)
        twin.model = self.model.copy()
        twin._data = twin.model.createData()
        twin._model0 = self._model0.copy()
        twin._data0 = twin._model0.createData()
        return twin

    # ----------------------------------------------------------------- input checks
    def _vector(self, x: np.ndarray, what: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (self.n,):
            raise StateShapeError(
                f"Robot '{self.name}': {what} must have shape ({self.n},), got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise StateShapeError(f"Robot '{self.name}': {what} must be finite, got {arr}")
        return arr

    def configuration(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration of joint positions q (n,): (cos, sin) on continuous joints.

        Args:
            q: Joint positions (n,) [rad] (prismatic: [m]).

        Returns:
            Pinocchio's q (nq,).
        """
        return self._coordinates.configuration(self._vector(q, "q"))

    def joint_positions(self, configuration: np.ndarray) -> np.ndarray:
        """Joint positions q (n,) of a Pinocchio configuration (nq,): `configuration` inverted.

        Args:
            configuration: Pinocchio's q (nq,): (cos, sin) on continuous joints.

        Returns:
            q (n,) [rad] (prismatic: [m]); a continuous joint's angle in (-pi, pi].
        """
        return self._coordinates.joint_positions(np.asarray(configuration, dtype=float))

    def frame_id(self, frame: str) -> int:
        """Pinocchio's id of a frame (ModelError listing the frames if there is none)."""
        return int(self._frame_id(frame))

    def _frame_id(self, frame: str) -> int:
        if not self.model.existFrame(frame):
            names = ", ".join(f.name for f in self.model.frames)
            raise ModelError(f"Robot '{self.name}': unknown frame '{frame}'; frames: {names}")
        return self.model.getFrameId(frame)

    # ----------------------------------------------------------------- dynamics
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia matrix M(q) by CRBA, symmetrised.

        Args:
            q: Joint positions (n,) [rad].

        Returns:
            M (n, n) [kg m^2].
        """
        upper = np.triu(pin.crba(self.model, self._data, self.configuration(q)))
        return upper + np.triu(upper, 1).T

    def coriolis(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Centrifugal and Coriolis torques C(q, v) v by RNEA without gravity.

        Args:
            q: Joint positions (n,) [rad].
            v: Joint velocities (n,) [rad/s].

        Returns:
            C(q, v) v (n,) [N m].
        """
        q, v = self.configuration(q), self._vector(v, "v")
        return pin.rnea(self._model0, self._data0, q, v, np.zeros(self.n)).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques G(q).

        Args:
            q: Joint positions (n,) [rad].

        Returns:
            G (n,) [N m].
        """
        return pin.computeGeneralizedGravity(self.model, self._data, self.configuration(q)).copy()

    # ----------------------------------------------------------------- actuators
    def valve_positions(self, q: np.ndarray) -> np.ndarray:
        """Actuator positions c(q) per valve: pin-to-pin lengths, q - mid-range for rotaries.

        A valve group's entry is its virtual actuator's coordinate, the A1-weighted mean of
        its members' (`hydftc.model.valve_groups`); `all_actuator_positions` gives each
        actuator's.

        Args:
            q: Joint positions (n,) [rad].

        Returns:
            c (n_v,) [m] (rotary entries [rad]), in valve order (joint order).
        """
        return self._per_valve(self.all_actuator_positions(q))

    def valve_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Actuator Jacobian per valve J_v = dc/dq (n_v, n) [m/rad] (rotary rows [-]).

        A valve of its own has its actuator's row of `all_actuator_jacobian`; a valve group the
        A1-weighted mean of its members' rows (the equal force share of identical cylinders).

        Args:
            q: Joint positions (n,) [rad].
        """
        return self._per_valve(self.all_actuator_jacobian(q))

    def _per_valve(self, rows: np.ndarray) -> np.ndarray:
        """Per-cylinder rows (n_a, ...) -> per-valve rows (n_v, ...): copies or weighted sums."""
        out = np.empty((len(self.valve_actuators), *rows.shape[1:]))
        for v, group in enumerate(self.valve_groups.members):
            out[v] = rows[group[0]] if len(group) == 1 else sum(
                self.valve_groups.weight[k] * rows[k] for k in group)
        return out

    def all_actuator_positions(self, q: np.ndarray) -> np.ndarray:
        """Each actuator's position c(q): pin-to-pin length, q - mid-range for a rotary one.

        Args:
            q: Joint positions (n,) [rad].

        Returns:
            c (n_a,) [m] (rotary entries [rad]), in the order of `all_actuators`.
        """
        q = self._vector(q, "q")
        pin.framesForwardKinematics(self.model, self._data, self.configuration(q))
        c = np.empty(len(self.all_actuators))  # (n_a,)
        for k, (spec, ids, bar) in enumerate(
                zip(self.all_actuators, self._pivot_ids, self.four_bars, strict=True)):
            i = spec.joint_index
            if bar is not None:
                c[k] = four_bar_length(q[i], bar.vector())[0]
            elif ids is None:
                c[k] = q[i] - self._q_mid[i]
            else:
                c[k] = np.linalg.norm(self._pivot_delta(ids))
        return c

    def all_actuator_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Each actuator's row of J_a = dc/dq from the pivot frames' linear Jacobians.

        Row k is dc_k/dq = e^T (J_rod - J_base), e the unit vector from base pin to rod pin.

        Args:
            q: Joint positions (n,) [rad].

        Returns:
            J_a (n_a, n) [m/rad] (rotary rows dimensionless).
        """
        q = self._vector(q, "q")
        pin.computeJointJacobians(self.model, self._data, self.configuration(q))
        pin.updateFramePlacements(self.model, self._data)
        jac = np.zeros((len(self.all_actuators), self.n))  # (n_a, n)
        for k, (spec, ids, bar) in enumerate(
                zip(self.all_actuators, self._pivot_ids, self.four_bars, strict=True)):
            i = spec.joint_index
            if ids is None:
                jac[k, i] = 1.0 if bar is None else four_bar_length(q[i], bar.vector())[1]
                continue
            delta = self._pivot_delta(ids)
            e = delta / np.linalg.norm(delta)  # (3,)
            j_base, j_rod = (self._linear_jacobian(fid) for fid in ids)
            jac[k] = e @ (j_rod - j_base)
        return jac

    def valve_supply(self, i: int) -> str:
        """The supply name of valve i (`DEFAULT_SUPPLY` unless its annotation names one)."""
        return getattr(self.valve_actuators[i], "supply", None) or DEFAULT_SUPPLY

    @property
    def supply_sensed(self) -> tuple[bool, ...]:
        """Per valve (n_v,), whether a supply-pressure sensor measures its supply port."""
        return tuple(self.valve_supply(i) in self.supply_sensors
                     for i in range(len(self.valve_actuators)))

    # ----------------------------------------------------------------- deprecated (0.2.0)
    @property
    def cylinders(self) -> tuple[ActuatorSpec, ...]:
        """Deprecated: `all_actuators` (it holds rotary actuators and motors too)."""
        warn_renamed("Robot.cylinders", "Robot.all_actuators")
        return self.all_actuators

    @property
    def actuators(self) -> tuple[ActuatorSpec, ...]:
        """Deprecated: `valve_actuators` (one per valve, not one per actuator)."""
        warn_renamed("Robot.actuators", "Robot.valve_actuators")
        return self.valve_actuators

    @property
    def valves(self) -> ValveGroups:
        """Deprecated: `valve_groups`."""
        warn_renamed("Robot.valves", "Robot.valve_groups")
        return self.valve_groups

    def cylinder_lengths(self, q: np.ndarray) -> np.ndarray:
        """Deprecated: `valve_positions` (per valve; rotary entries are angles)."""
        warn_renamed("Robot.cylinder_lengths", "Robot.valve_positions")
        return self.valve_positions(q)

    def actuator_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Deprecated: `valve_jacobian` (J_v, per valve)."""
        warn_renamed("Robot.actuator_jacobian", "Robot.valve_jacobian")
        return self.valve_jacobian(q)

    def member_lengths(self, q: np.ndarray) -> np.ndarray:
        """Deprecated: `all_actuator_positions`."""
        warn_renamed("Robot.member_lengths", "Robot.all_actuator_positions")
        return self.all_actuator_positions(q)

    def member_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Deprecated: `all_actuator_jacobian` (J_a, per actuator)."""
        warn_renamed("Robot.member_jacobian", "Robot.all_actuator_jacobian")
        return self.all_actuator_jacobian(q)

    def _pivot_delta(self, ids: tuple[int, int]) -> np.ndarray:
        """Rod pin minus base pin, world frame (3,) [m]; placements must be up to date."""
        return self._data.oMf[ids[1]].translation - self._data.oMf[ids[0]].translation

    def _linear_jacobian(self, fid: int) -> np.ndarray:
        """d(frame origin)/dq (3, n) [m/rad]; joint Jacobians must be up to date."""
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return pin.getFrameJacobian(self.model, self._data, fid, frame)[:3]

    # ----------------------------------------------------------------- frames
    def frame_position(self, frame: str, q: np.ndarray) -> np.ndarray:
        """World position of a frame's origin.

        Args:
            frame: Frame name.
            q: Joint positions (n,) [rad].

        Returns:
            Position (3,) [m].
        """
        fid = self._frame_id(frame)
        pin.framesForwardKinematics(self.model, self._data, self.configuration(q))
        return self._data.oMf[fid].translation.copy()

    def frame_jacobian(self, frame_name: str, q: np.ndarray) -> np.ndarray:
        """Frame Jacobian in LOCAL_WORLD_ALIGNED (origin at the frame, world axes).

        Args:
            frame_name: Frame name.
            q: Joint positions (n,) [rad].

        Returns:
            J (6, n): rows 0-2 linear [m/rad], rows 3-5 angular [rad/rad].
        """
        fid = self._frame_id(frame_name)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return pin.computeFrameJacobian(self.model, self._data, self.configuration(q), fid,
                                        frame).copy()

    # ----------------------------------------------------------------- load-time checks
    def _resolve_pivots(self, source: str) -> tuple[tuple[int, int] | None, ...]:
        """Pivot frame ids per cylinder (None: c from q alone).

        Also sets self._chains (per cylinder, the q indices of the joints its c depends on) and
        self.four_bars.
        """
        ids: list[tuple[int, int] | None] = []
        chains: list[tuple[int, ...]] = []
        bars: list[FourBar | None] = []
        for spec in self.all_actuators:
            bars.append(None)
            if spec.kind in ROTATING_KINDS or spec.linkage is not None:
                _check_rotary_joint(self.model, spec, source)
                ids.append(None)
                chains.append((spec.joint_index,))
                if spec.linkage is not None:
                    bars[-1] = self._four_bar(spec, spec.linkage, source)
                continue
            chains.append(_check_pivot_bodies(self.model, spec, source))
            ids.append(
                (self.model.getFrameId(spec.base_frame), self.model.getFrameId(spec.rod_frame))
            )
        self._chains: tuple[tuple[int, ...], ...] = tuple(chains)
        self.four_bars: tuple[FourBar | None, ...] = tuple(bars)
        return tuple(ids)

    def _four_bar(self, spec: ActuatorSpec, linkage: LinkageSpec, source: str) -> FourBar:
        """The four-bar of a linkage-driven cylinder, from its pin frames."""
        jid = spec.joint_index + 1  # fixed base: joint id = q index + 1 for 1-DOF joints
        axis = joint_kind_and_axis(self.model, jid)[1]
        where = f"{source}: <hydftc:linkage> of actuator '{spec.name}'"
        return four_bar_from_frames(self.model, jid, axis, linkage, where)

    def _check_mass_matrix(self, source: str) -> None:
        """M(q) at mid-range must be positive definite: every joint moves some inertia."""
        mass = self.mass_matrix(self._q_mid)  # (n, n)
        for i, name in enumerate(self.joint_names):
            if not mass[i, i] > 0.0:
                raise ModelError(
                    f"{source}: joint '{name}' moves no inertia (M[{i},{i}] = {mass[i, i]:.3g}); "
                    "a link after it needs an <inertial>"
                )
        if np.linalg.eigvalsh(mass)[0] <= 0.0:
            raise ModelError(f"{source}: the mass matrix at mid-range is not positive definite "
                             f"(eigenvalues {np.linalg.eigvalsh(mass)})")

    def _check_ranges(self, source: str) -> None:
        """Sample each actuator's joints: stroke, chamber volumes and lever arm must stay valid.

        An actuator whose c depends on its joint only is sampled along that joint's range (the
        others at mid-range); one spanning several joints on a grid over their ranges.
        """
        for k, (spec, ids, chain) in enumerate(
                zip(self.all_actuators, self._pivot_ids, self._chains, strict=True)):
            i = spec.joint_index
            if len(chain) == 1:
                qs = np.tile(self._q_mid, (RANGE_SAMPLES, 1))  # (N, n)
                qs[:, i] = np.linspace(self.range_min[i], self.range_max[i], RANGE_SAMPLES)
            else:
                qs = self._grid(chain, RANGE_GRID_POSES)  # (N, n)
            where = f"{source}: actuator '{spec.name}' on joint '{spec.joint}'"
            pose = self._pose_label(qs, chain)
            bar = self.four_bars[k]
            if bar is not None:
                check_four_bar(bar, qs[:, i], pose, where)
            c, ja = self._length_and_lever(k, ids, qs)  # (N,), (N,)
            if spec.kind == "cylinder":
                _check_stroke(spec, c, pose, where)
            _check_volumes(spec, c, pose, where)
            _check_lever(ja, pose, where)
        self._check_group_levers(source)
        if len(self.all_actuators) > self.n or any(len(chain) > 1 for chain in self._chains):
            self._check_jacobian(source)

    def _check_group_levers(self, source: str) -> None:
        """The members of a valve group must push their joint the same way (one pressure pair).

        Each member's lever keeps one sign over the range (`_check_lever`); compared at
        mid-range, a member of the other sign would fight the others at every pressure.
        """
        jac = self.all_actuator_jacobian(self._q_mid)  # (n_a, n)
        for v, group in enumerate(self.valve_groups.members):
            joint = self.valve_actuators[v].joint_index
            first = self.all_actuators[group[0]]
            for k in group[1:]:
                if np.sign(jac[k, joint]) != np.sign(jac[group[0], joint]):
                    spec = self.all_actuators[k]
                    raise ModelError(
                        f"{source}: <hydftc:actuator> '{spec.name}': attribute 'valve' = "
                        f"'{spec.valve}' joins '{first.name}', whose lever arm on joint "
                        f"'{spec.joint}' has the other sign ({jac[k, joint]:.4g} against "
                        f"{jac[group[0], joint]:.4g} at mid-range); allowed: members of one "
                        "valve group that extend together (mirror the pins)"
                    )

    def _grid(self, joints: tuple[int, ...], poses: int) -> np.ndarray:
        """A grid over the ranges of `joints` (the others at mid-range), about `poses` rows.

        Returns:
            Poses (N, n) [rad]; at least 2 samples per joint, both ends of every range included.
        """
        per_joint = max(2, int(poses ** (1.0 / len(joints))))
        axes = [np.linspace(self.range_min[j], self.range_max[j], per_joint) for j in joints]
        qs = np.tile(self._q_mid, (per_joint ** len(joints), 1))  # (N, n)
        qs[:, list(joints)] = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(
            -1, len(joints)
        )
        return qs

    def _pose_label(self, qs: np.ndarray, joints: tuple[int, ...]):
        """A function k -> text naming the k-th pose of qs (N, n) by its values on `joints`."""
        if len(joints) == 1:
            return lambda k: f"q = {qs[k, joints[0]]:.4f} rad"
        names = ", ".join(self.joint_names[j] for j in joints)
        return lambda k: (f"q[{names}] = ({', '.join(f'{qs[k, j]:.4f}' for j in joints)}) rad")

    def _check_jacobian(self, source: str) -> None:
        """J_a must keep full column rank on a grid over all joint ranges.

        Checked where some cylinder spans several joints or some joint has several cylinders
        (otherwise J_a is diagonal and the lever check suffices): J_a (n_a, n), the plant's, and
        the controller's J_v (n_v, n) of the valves (`actuator_jacobian`), whose transpose
        eq. (30) solves. The measure is the inverse condition number s_min / s_max of each
        with its rows scaled to unit norm, which is independent of the actuators' units and
        sizes.
        """
        # A continuous joint carries a motor (row e_i) and no cylinder spans it (refused at
        # load), so its column of J_a is e_i at every angle: it is held at 0 (A80).
        bounded = tuple(int(j) for j in np.flatnonzero(~self.continuous))
        qs = self._grid(bounded, JACOBIAN_GRID_POSES)  # (N, n)
        members = np.array([self.all_actuator_jacobian(q) for q in qs])  # (N, n_a, n)
        valves = np.array([self._per_valve(jac) for jac in members])  # (N, n_v, n)
        joints = [spec.joint_index for spec in self.all_actuators]
        grouped = {k for k, joint in enumerate(joints) if joints.count(joint) > 1}
        spanning = ", ".join(
            s.name
            for k, (s, chain) in enumerate(zip(self.all_actuators, self._chains, strict=True))
            if len(chain) > 1 or k in grouped
        )  # fmt: skip
        functions = (self.all_actuator_jacobian, self.valve_jacobian)
        for jac, name, of in zip((members, valves), ("J_a", "J_v of the valves"), functions,
                                 strict=True):
            rcond = row_normalised_rcond(jac)  # (N,)
            q, worst = self._refined_rcond(of, qs[np.argsort(rcond)[:JACOBIAN_REFINE_STARTS]],
                                           bounded)
            if not worst >= MIN_JACOBIAN_RCOND:
                raise ModelError(
                    f"{source}: the actuator Jacobian {name} loses full column rank at "
                    f"{self._pose_label(q[None], bounded)(0)}: inverse condition number "
                    f"{worst:.3g} of its row-normalised form, allowed >= {MIN_JACOBIAN_RCOND} "
                    f"over the joint ranges; move the pins of {spanning}"
                )

    def _refined_rcond(self, jacobian, starts: np.ndarray,
                       joints: tuple[int, ...]) -> tuple[np.ndarray, float]:
        """(pose (n,), value): the least row-normalised rcond of `jacobian` near the starts.

        A local search over `joints` within their ranges from each start (N, n), so a
        near-singular pose between grid points is found (A142).
        """
        cols = list(joints)

        def rcond(x: np.ndarray) -> float:
            q = starts[0].copy()
            q[cols] = x
            return float(row_normalised_rcond(jacobian(q)[None])[0])

        found = local_minimum(rcond, starts[:, cols], self.range_min[cols],
                              self.range_max[cols])
        q = starts[0].copy()
        q[cols] = found.x
        return q, found.value

    def _length_and_lever(
        self, k: int, ids: tuple[int, int] | None, qs: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Cylinder k's c_k [m] and dc_k/dq_i [m/rad] on its joint i at each row of qs (N, n).

        The values of `all_actuator_positions` and `all_actuator_jacobian`, for one actuator,
        with one kinematics pass per row; (N,) each.
        """
        i = self.all_actuators[k].joint_index
        bar = self.four_bars[k]
        if bar is not None:
            c, ja = np.array([four_bar_length(q, bar.vector()) for q in qs[:, i]]).T
            return c, ja
        if ids is None:  # rotary: c = q - mid-range, dc/dq = 1
            return qs[:, i] - self._q_mid[i], np.ones(len(qs))
        c, ja = np.empty(len(qs)), np.empty(len(qs))  # (N,), (N,)
        for k, q in enumerate(qs):
            pin.computeJointJacobians(self.model, self._data, self.configuration(q))
            pin.updateFramePlacements(self.model, self._data)
            delta = self._pivot_delta(ids)  # (3,)
            c[k] = math.sqrt(delta.dot(delta))  # np.linalg.norm's value, without its overhead
            # (3, n) Jacobians; Pinocchio returns a 1-D array for n = 1
            j_base, j_rod = (self._linear_jacobian(fid).reshape(3, self.n)[:, i] for fid in ids)
            ja[k] = (delta / c[k]) @ (j_rod - j_base)
        return c, ja


def _check_stroke(spec: ActuatorSpec, c: np.ndarray, pose, where: str) -> None:
    """The cylinder length must stay within [retracted, retracted + stroke]."""
    lo, hi = spec.retracted_length, spec.retracted_length + spec.stroke
    k_lo, k_hi = int(np.argmin(c)), int(np.argmax(c))
    if c[k_lo] < lo:
        raise ModelError(
            f"{where}: cylinder length reaches {c[k_lo]:.5f} m at {pose(k_lo)}, "
            f"{1e3 * (lo - c[k_lo]):.2f} mm below retracted_length = {lo} m; allowed "
            f"[{lo}, {hi:.6g}] m over the joint range"
        )
    if c[k_hi] > hi:
        raise ModelError(
            f"{where}: cylinder length reaches {c[k_hi]:.5f} m at {pose(k_hi)}, "
            f"{1e3 * (c[k_hi] - hi):.2f} mm beyond retracted_length + stroke = {hi:.6g} m; "
            f"allowed [{lo}, {hi:.6g}] m over the joint range"
        )


def _check_volumes(spec: ActuatorSpec, c: np.ndarray, pose, where: str) -> None:
    """Both chamber volumes must stay positive over the joint range."""
    v1, v2 = spec.chamber_volumes(c)  # (N,), (N,)
    for vol, label, attr in ((v1, "V1 (cap)", "volume_cap"), (v2, "V2 (rod)", "volume_rod")):
        k = int(np.argmin(vol))
        if vol[k] <= 0.0:
            raise ModelError(
                f"{where}: chamber volume {label} = {vol[k]:.4g} m^3 at {pose(k)} "
                f"must be > 0; increase {attr} = {getattr(spec, attr)} m^3"
            )


def _check_lever(ja: np.ndarray, pose, where: str) -> None:
    """dc/dq must not vanish or change sign within the joint range (dead centre)."""
    k = int(np.argmin(np.abs(ja)))
    if abs(ja[k]) < MIN_LEVER_ARM or not (np.all(ja > 0.0) or np.all(ja < 0.0)):
        raise ModelError(
            f"{where}: lever arm dc/dq = {ja[k]:.3g} at {pose(k)}; |dc/dq| must stay "
            f">= {MIN_LEVER_ARM} with one sign over the joint range (cylinder passes dead centre)"
        )


def row_normalised_rcond(jac: np.ndarray) -> np.ndarray:
    """s_min / s_max of each matrix of jac (N, m, n), m >= n, its rows scaled to unit norm (N,)."""
    rows = jac / np.linalg.norm(jac, axis=2, keepdims=True)
    singular = np.linalg.svd(rows, compute_uv=False)  # (N, n), descending
    return singular[:, -1] / singular[:, 0]


def _readonly(x: np.ndarray, dtype: type = float) -> np.ndarray:
    """A read-only copy (float unless told)."""
    arr: np.ndarray = np.array(x, dtype=dtype)
    arr.setflags(write=False)
    return arr


def load_robot(path: str | Path) -> Robot:
    """Load a hydftc-annotated URDF.

    Args:
        path: Path of the URDF file, or the name of a robot shipped with hydftc
            (``"hyq_leg"``, see `hydftc.core.resources`).

    Returns:
        A new Robot; the checks of a file content already loaded in this process are not
        repeated (see `_checked_robot`).

    Raises:
        ModelError: The file is missing or invalid (one-line message naming file, element,
            attribute, value and what is allowed).
    """
    resolved = resolve(ROBOTS, path, ModelError)
    try:
        digest = hashlib.sha256(resolved.read_bytes()).hexdigest()
    except OSError:  # missing or unreadable: the loader's own one-line error
        return Robot(resolved)
    return _checked_robot(resolved, digest).copy()


@functools.lru_cache(maxsize=LOADED_ROBOTS)
def _checked_robot(path: Path, digest: str) -> Robot:
    """The Robot of `path` whose content has SHA-256 `digest`, loaded and checked once.

    The load-time checks sample each actuator's range with one kinematics pass per pose (0.4 s
    for the HyQ leg), and a sweep or a `compare` loads the same file for every run; they are pure
    functions of the file's content, so a file already checked in this process is not checked
    again. An edited file has another digest and is loaded anew; a file that fails raises each
    time (exceptions are not cached).
    """
    del digest  # part of the cache key only
    return Robot(path)
