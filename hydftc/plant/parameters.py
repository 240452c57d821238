"""Plant parameters and preallocated workspace for the compiled derivative."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.actuators.parameters import ActuatorArrays
from hydftc.model.robot import Robot
from hydftc.model.tree import KinematicTree, export_tree, scaled_masses
from hydftc.plant.kinematics_kernel import kinematics_layout, kinematics_source, load_kernel
from hydftc.scenario.disturbances import Disturbances


class PlantParams(NamedTuple):
    """The true plant: rigid bodies, actuators, where they attach, and what disturbs them.

    Attributes:
        tree: Kinematic tree exported from the robot's Pinocchio model.
        kinematics: Address of the tree's kinematics kernel, specialised to this plant (a numba
            cfunc of `KERNEL_SIGNATURE`, see `hydftc.plant.kinematics_kernel`; its module keeps
            it alive for the life of the process).
        actuators: Hydraulic parameters, actuator i drives joint i.
        base_frame: Tree-frame index of each cylinder's base pivot (n,) (-1 for rotary).
        rod_frame: Tree-frame index of each cylinder's rod pivot (n,) (-1 for rotary).
        end_effector_frame: Tree-frame index of the end effector (external force point).
        disturbances: Friction, external force, matched disturbance, leakage faults.
        orifice_transition: Laminar transition pressure of the regularised orifice roots [Pa].
        pressure_tolerance: How far outside [Pr, Ps] a pressure may go before the run stops [Pa].
    """

    tree: KinematicTree
    kinematics: int
    actuators: ActuatorArrays
    base_frame: np.ndarray
    rod_frame: np.ndarray
    end_effector_frame: int
    disturbances: Disturbances
    orifice_transition: float
    pressure_tolerance: float


class PlantWorkspace(NamedTuple):
    """Scratch arrays reused by every derivative evaluation (no allocation in the hot path).

    mass, bias, length, jacobian and end_effector_jacobian are views into `kinematics`, the
    output of the plant's kinematics kernel.
    """

    kinematics: np.ndarray  # (kinematics_layout(n).size,)
    mass: np.ndarray  # (n, n) M(q) [kg m^2]
    bias: np.ndarray  # (n,) C(q, v) v + G(q) [N m]
    length: np.ndarray  # (n,) actuator coordinates c [m]
    jacobian: np.ndarray  # (n, n) J_a = dc/dq [m/rad]
    end_effector_jacobian: np.ndarray  # (3, n) [m/rad]
    force: np.ndarray  # (3,) external force [N]
    torque: np.ndarray  # (n,) generalized force [N m]
    cholesky: np.ndarray  # (n, n)
    k1: np.ndarray  # (4n,) RK4 stages
    k2: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    stage: np.ndarray  # (4n,)
    fault: np.ndarray  # (n,) leakage fault C_t(t) [m^3/(s sqrt(Pa))] at time_terms_at
    matched: np.ndarray  # (n,) matched disturbance f(t) at time_terms_at
    time_terms_at: np.ndarray  # (1,) time [s] of force, fault and matched; NaN: not yet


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


def build_plant(
    robot: Robot,
    actuators: ActuatorArrays,
    disturbances: Disturbances,
    mass_scale: np.ndarray | None = None,
    orifice_transition: float = 1.0e4,
    pressure_tolerance: float = 4.0e6,
) -> PlantParams:
    """Assemble the plant parameters from a loaded robot.

    Args:
        robot: The loaded robot (Pinocchio model + actuator specs).
        actuators: Actuator arrays (possibly with true-plant mismatch applied).
        disturbances: Disturbances and faults acting on the plant.
        mass_scale: Factor on each body's mass and inertia (n,) [-]; None for 1.
        orifice_transition: Regularisation pressure of the orifice roots [Pa].
        pressure_tolerance: Allowed excursion outside [Pr, Ps] before the run stops [Pa].
    """
    names, base, rod, ee = pivot_frame_names(robot)
    tree = export_tree(robot.model, names)
    if mass_scale is not None:
        tree = scaled_masses(tree, np.asarray(mass_scale, dtype=float))
    kinematics = load_kernel(kinematics_source(tree, actuators.kind, base, rod, ee)).address
    return PlantParams(
        tree=tree,
        kinematics=kinematics,
        actuators=actuators,
        base_frame=base,
        rod_frame=rod,
        end_effector_frame=ee,
        disturbances=disturbances,
        orifice_transition=float(orifice_transition),
        pressure_tolerance=float(pressure_tolerance),
    )


def make_workspace(params: PlantParams) -> PlantWorkspace:
    """Allocate the scratch arrays for a plant once."""
    n = params.actuators.area_cap.shape[0]
    layout = kinematics_layout(n)
    kinematics = np.zeros(layout.size)

    def view(start: int, *shape: int) -> np.ndarray:
        return kinematics[start : start + int(np.prod(shape))].reshape(shape)

    return PlantWorkspace(
        kinematics=kinematics,
        mass=view(layout.mass, n, n),
        bias=view(layout.bias, n),
        length=view(layout.length, n),
        jacobian=view(layout.jacobian, n, n),
        end_effector_jacobian=view(layout.end_effector_jacobian, 3, n),
        force=np.zeros(3),
        torque=np.zeros(n),
        cholesky=np.zeros((n, n)),
        k1=np.zeros(4 * n),
        k2=np.zeros(4 * n),
        k3=np.zeros(4 * n),
        k4=np.zeros(4 * n),
        stage=np.zeros(4 * n),
        fault=np.zeros(n),
        matched=np.zeros(n),
        time_terms_at=np.full(1, np.nan),
    )
