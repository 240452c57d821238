"""Plant parameters and the preallocated workspace of the compiled derivative."""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np

from hydftc.actuators.parameters import ActuatorArrays
from hydftc.faults.channels import N_PLANT_CHANNELS
from hydftc.model.robot import Robot
from hydftc.model.tree import KinematicTree
from hydftc.scenario.disturbances import Disturbances


class PlantParams(NamedTuple):
    """The true plant: rigid bodies, actuators, where they attach, and what disturbs them.

    Built by `hydftc.plant.build_plant`, which also generates the plant's compiled kernels.

    Attributes:
        tree: Kinematic tree exported from the robot's Pinocchio model.
        kinematics: Address of the plant's kinematics kernel (see `hydftc.plant.kernels`);
            valid in the process that built the plant; `with_loaded_kernels` derives it (and
            `parameters`) afresh, as `simulate` does, after a pickle or a `_replace`.
        derivative: Address of the plant's derivative kernel (likewise).
        parameters: The derivative kernel's runtime parameters (m,) (`hydftc.plant.kernels`).
        actuators: Hydraulic parameters, actuator i drives joint i.
        base_frame: Tree-frame index of each cylinder's base pivot (n,) (-1 for rotary).
        rod_frame: Tree-frame index of each cylinder's rod pivot (n,) (-1 for rotary).
        end_effector_frame: Tree-frame index of the end effector (external force point).
        disturbances: Friction, external force, matched disturbance, leakage faults.
        orifice_transition: Laminar transition pressure of the regularised orifice roots [Pa].
        pressure_tolerance: How far outside [Pr, Ps] a pressure may go before the run stops [Pa].
        stop_at_limit: Whether an actuator beyond an end of its stroke stops the run
            (`simulation.on_limit = "stop"`) rather than running on its end stop.
    """

    tree: KinematicTree
    kinematics: int
    derivative: int
    parameters: np.ndarray
    actuators: ActuatorArrays
    base_frame: np.ndarray
    rod_frame: np.ndarray
    end_effector_frame: int
    disturbances: Disturbances
    orifice_transition: float
    pressure_tolerance: float
    stop_at_limit: bool = False


class KinematicsLayout(NamedTuple):
    """Offsets of M, C v + G, c, J_a and the end-effector Jacobian in the kinematics output."""

    mass: int
    bias: int
    length: int
    jacobian: int
    end_effector_jacobian: int
    size: int


def kinematics_shapes(n: int) -> dict[str, tuple[int, ...]]:
    """Parts of the kinematics kernel's output of an n-joint plant, in order, and their shapes.

    M, C v + G, c, J_a and the end-effector linear Jacobian, each row-major; the names are the
    `PlantWorkspace` views into it.
    """
    return {"mass": (n, n), "bias": (n,), "length": (n,), "jacobian": (n, n),
            "end_effector_jacobian": (3, n)}


def time_term_shapes(n: int) -> dict[str, tuple[int, ...]]:
    """Parts of the derivative kernel's time-terms input, in order, and their shapes.

    plant_faults holds the plant fault channels (`hydftc.faults.channels`), one row each; its
    first row, internal leakage, sits where the leakage fault always was.
    """
    return {"force": (3,), "plant_faults": (N_PLANT_CHANNELS, n), "matched": (n,)}


def kinematics_layout(n: int) -> KinematicsLayout:
    """Offsets of the parts of the kinematics output of an n-joint plant (`kinematics_shapes`)."""
    sizes = [math.prod(shape) for shape in kinematics_shapes(n).values()]
    return KinematicsLayout(*itertools.accumulate(sizes, initial=0))


class PlantWorkspace(NamedTuple):
    """Scratch arrays reused by every derivative evaluation (no allocation in the hot path).

    mass, bias, length, jacobian and end_effector_jacobian are views into `kinematics` (the
    kinematics kernel's output); force, plant_faults and matched are views into `time_terms` (an
    input of the derivative kernel).
    """

    kinematics: np.ndarray  # (kinematics_layout(n).size,)
    mass: np.ndarray  # (n, n) M(q) [kg m^2]
    bias: np.ndarray  # (n,) C(q, v) v + G(q) [N m]
    length: np.ndarray  # (n,) actuator coordinates c [m]
    jacobian: np.ndarray  # (n, n) J_a = dc/dq [m/rad]
    end_effector_jacobian: np.ndarray  # (3, n) [m/rad]
    time_terms: np.ndarray  # (3 + (C + 1) n,) force, plant_faults, matched at time_terms_at
    force: np.ndarray  # (3,) external force F_d(t) [N]
    plant_faults: np.ndarray  # (C, n) plant fault channels at t [channel units]
    matched: np.ndarray  # (n,) matched disturbance f(t)
    time_terms_at: np.ndarray  # (1,) time [s] of the time terms; NaN: not yet
    sines: np.ndarray  # (K,) scratch: the matched disturbance's sinusoids at time_terms_at
    torque: np.ndarray  # (n,) generalized force [N m]
    cholesky: np.ndarray  # (n, n)
    slopes: np.ndarray  # (4, 4n) RK4 / BS3 slopes k1..k4
    stage: np.ndarray  # (4n,) RK4 / BS3 stage state
    step_state: np.ndarray  # (5,) BS3: next step [s], accepted, rejected, failed, worst index
    error_scale: np.ndarray  # (4n,) BS3 absolute-error scale: 1 (q, v), P_s (P1, P2) [SI]


def pivot_frame_names(robot: Robot) -> tuple[list[str], np.ndarray, np.ndarray, int]:
    """Frames the plant needs and the index of each in the exported list.

    Returns:
        (names, base_index (n,), rod_index (n,), end_effector_index).
    """
    names: list[str] = []
    base = np.full(robot.n, -1, dtype=np.int64)
    rod = np.full(robot.n, -1, dtype=np.int64)
    for i, spec in enumerate(robot.actuators):
        if spec.kind == "rotary":
            continue
        base[i] = len(names)
        names.append(spec.base_frame)
        rod[i] = len(names)
        names.append(spec.rod_frame)
    names.append(robot.end_effector)
    return names, base, rod, len(names) - 1


def layout_size(shapes: dict[str, tuple[int, ...]]) -> int:
    """Number of elements of a flat buffer holding the given parts."""
    return sum(math.prod(shape) for shape in shapes.values())


def layout_views(buffer: np.ndarray, shapes: dict[str, tuple[int, ...]]) -> dict[str, np.ndarray]:
    """Consecutive views of the given names and shapes into a flat buffer (any dtype)."""
    ends = itertools.accumulate(math.prod(shape) for shape in shapes.values())
    return {
        name: buffer[end - math.prod(shape) : end].reshape(shape)
        for (name, shape), end in zip(shapes.items(), ends, strict=True)
    }


def make_workspace(params: PlantParams) -> PlantWorkspace:
    """Allocate the scratch arrays for a plant once."""
    n = params.actuators.area_cap.shape[0]
    kinematics = np.zeros(kinematics_layout(n).size)
    time_terms = np.zeros(layout_size(time_term_shapes(n)))
    return PlantWorkspace(
        kinematics=kinematics,
        **layout_views(kinematics, kinematics_shapes(n)),
        time_terms=time_terms,
        **layout_views(time_terms, time_term_shapes(n)),
        time_terms_at=np.full(1, np.nan),
        sines=np.zeros(params.disturbances.matched_omega.shape[0]),
        torque=np.zeros(n),
        cholesky=np.zeros((n, n)),
        slopes=np.zeros((4, 4 * n)),
        stage=np.zeros(4 * n),
        step_state=np.zeros(5),
        error_scale=np.concatenate([np.ones(2 * n), np.tile(params.actuators.supply_pressure, 2)]),
    )
