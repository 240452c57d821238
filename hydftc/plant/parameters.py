"""The plant as data (`PlantDescription`), compiled (`PlantParams`), and its scratch workspace."""

from __future__ import annotations

import itertools
import math
from typing import Any, NamedTuple, NoReturn

import numpy as np

from hydftc.actuators.parameters import ActuatorArrays
from hydftc.actuators.supply import SupplyModel, supply_state_count
from hydftc.actuators.valve import ValveDynamics, state_size
from hydftc.core.errors import CompiledCodeError
from hydftc.faults.channels import N_PLANT_CHANNELS
from hydftc.model.robot import Robot
from hydftc.model.tree import KinematicTree
from hydftc.scenario.contact import Contacts, contact_count
from hydftc.scenario.disturbances import Disturbances


class PlantDescription(NamedTuple):
    """The true plant as data: rigid bodies, actuators, where they attach, what disturbs them.

    Pure and picklable (arrays and numbers only): what a scenario holds and what crosses process
    boundaries. Built by `hydftc.plant.build_plant`; `hydftc.plant.compile_plant` turns it into
    the `PlantParams` compiled code runs on.

    Attributes:
        tree: Kinematic tree exported from the robot's Pinocchio model.
        actuators: Hydraulic parameters per valve (n_v >= n), in joint order: the
            virtual actuators the controller sees; the plant reads their valve, supply, oil
            and nominal leakage.
        cylinders: Parameters of every actuator (n_a): the plant reads their areas, chamber
            volumes, strokes and end stops (`hydftc.model.valve_groups`).
        valve_of: Valve of each cylinder (n_a,) int64.
        valve_weight: A1_k over its valve's sum of A1 (n_a,) [-]: the valve's coordinate and
            J_v row are the weighted sums of its cylinders' (1.0 for a valve of its own).
        base_frame: Tree-frame index of each cylinder's base pivot (n_a,) (-1 for rotary and
            linkage-driven actuators).
        rod_frame: Tree-frame index of each cylinder's rod pivot (n_a,) (-1 likewise).
        end_effector_frame: Tree-frame index of the end effector (external force point).
        disturbances: Friction, external force, matched disturbance, leakage faults.
        orifice_transition: Laminar transition pressure of the regularised orifice roots [Pa].
        pressure_tolerance: How far above Ps a pressure may go before the run stops [Pa].
        vapour_pressure: Vapour pressure, the chambers' pressure floor (absolute) [Pa]
            (`hydftc.actuators.cavitation`).
        cavitation_band: Width of the floor's transition [Pa]; a pressure below
            vapour_pressure - cavitation_band stops the run.
        air_fraction: Entrained air volume fraction at atmospheric pressure [-] (0: the
            paper's constant bulk modulus above the floor).
        valve: Valve dynamics of the true plant (`hydftc.actuators.valve`); with the second-order
            spool the state is [q (n), v (n), P1, P2, x_s, x_s' (n_v each)] (2n + 4n_v,).
        supply: The supply (`hydftc.actuators.supply`): ideal (constant Ps), or a pump, relief
            valve and accumulator whose pressure is the state's last entry (`supply_index`).
        contacts: Contacts with the ground or soil at named frames (`hydftc.scenario.contact`),
            true plant only (the controller's nominal model has none).
        stop_at_limit: Whether an actuator beyond an end of its stroke stops the run
            (`simulation.on_limit = "stop"`) rather than running on its end stop.
    """

    tree: KinematicTree
    actuators: ActuatorArrays
    cylinders: ActuatorArrays
    valve_of: np.ndarray
    valve_weight: np.ndarray
    base_frame: np.ndarray
    rod_frame: np.ndarray
    end_effector_frame: int
    disturbances: Disturbances
    orifice_transition: float
    pressure_tolerance: float
    vapour_pressure: float
    cavitation_band: float
    air_fraction: float
    valve: ValveDynamics
    supply: SupplyModel
    contacts: Contacts
    stop_at_limit: bool = False


class _CompiledPlantFields(NamedTuple):
    """The fields of `PlantParams`."""

    actuators: ActuatorArrays
    cylinders: ActuatorArrays  # (n_a,) entries: the strokes the end-stop check reads
    disturbances: Disturbances
    orifice_transition: float  # [Pa]
    pressure_tolerance: float  # [Pa]
    vapour_pressure: float  # [Pa]
    cavitation_band: float  # [Pa]
    air_fraction: float  # [-]
    valve: ValveDynamics
    supply: SupplyModel
    stop_at_limit: bool
    kinematics: int  # address of the kinematics kernel (this process only)
    derivative: int  # address of the derivative kernel (this process only)
    parameters: np.ndarray  # (m,) the derivative kernel's runtime parameters
    contacts: Contacts  # (k,) entries: sizes the workspace, recorded contact forces


class PlantParams(_CompiledPlantFields):
    """A compiled plant: what compiled code runs on, and the kernels generated for it.

    Made only by `hydftc.plant.compile_plant` from a `PlantDescription` (about 4 ms once the
    kernels are in the disk caches). It holds the description's actuators, disturbances, valve
    dynamics and limits (the fields of the same name) and the kernels' addresses and runtime
    parameters (`hydftc.plant.kernels`), but not the kinematic tree and the pivot frames, which
    are folded into the kernels: every NamedTuple field is an argument of the compiled loop, and its
    compile time grows with their number. The addresses are valid in the process that compiled
    the plant and the parameters are derived from the description, so a compiled plant is
    neither pickled nor changed: both raise `CompiledCodeError`. Pickle or change the
    description, and compile that.
    """

    __slots__ = ()

    def __reduce__(self) -> NoReturn:
        raise CompiledCodeError(
            "a compiled plant (PlantParams) holds kernel addresses valid in this process only "
            "and cannot be pickled: pickle the PlantDescription it was compiled from and "
            "compile_plant it there"
        )

    def _replace(self, **changes: Any) -> NoReturn:
        """Refused: a changed field would keep the kernels compiled for the old ones."""
        raise CompiledCodeError(
            f"a compiled plant (PlantParams) is not changed ({', '.join(sorted(changes))}): "
            "change the PlantDescription it was compiled from and compile_plant that"
        )


# Either form of a plant: for what reads only the description's fields.
Plant = PlantDescription | PlantParams


class KinematicsLayout(NamedTuple):
    """Offsets of the parts of the kinematics output (`kinematics_shapes`), and its size."""

    mass: int
    bias: int
    length: int
    jacobian: int
    end_effector_jacobian: int
    cylinder_length: int
    cylinder_jacobian: int
    contact_position: int
    contact_jacobian: int
    size: int


def kinematics_shapes(
    n: int, cylinders: int, valves: int | None = None, contacts: int = 0
) -> dict[str, tuple[int, ...]]:
    """Parts of the kinematics kernel's output of a plant, in order, and their shapes.

    M, C v + G (n joints), c and J_v per valve (`valves` of them, None: n), the end-effector
    linear Jacobian, c and J_a per cylinder (`cylinders` of them), then the position and linear
    Jacobian of each contact frame (`contacts` of them: none, and nothing changes, without
    contact), each row-major; the names are the `PlantWorkspace` views into it.
    """
    n_v = n if valves is None else valves
    return {"mass": (n, n), "bias": (n,), "length": (n_v,), "jacobian": (n_v, n),
            "end_effector_jacobian": (3, n), "cylinder_length": (cylinders,),
            "cylinder_jacobian": (cylinders, n), "contact_position": (contacts, 3),
            "contact_jacobian": (contacts, 3, n)}


def time_term_shapes(n: int) -> dict[str, tuple[int, ...]]:
    """Parts of the derivative kernel's time-terms input for n valves, in order, and shapes.

    plant_faults holds the plant fault channels (`hydftc.faults.channels`), one row each; its
    first row, internal leakage, sits where the leakage fault always was.
    """
    return {"force": (3,), "plant_faults": (N_PLANT_CHANNELS, n), "matched": (n,)}


def kinematics_layout(
    n: int, cylinders: int, valves: int | None = None, contacts: int = 0
) -> KinematicsLayout:
    """Offsets of the parts of the kinematics output of a plant (`kinematics_shapes`)."""
    sizes = [math.prod(shape)
             for shape in kinematics_shapes(n, cylinders, valves, contacts).values()]
    return KinematicsLayout(*itertools.accumulate(sizes, initial=0))


class PlantWorkspace(NamedTuple):
    """Scratch arrays reused by every derivative evaluation (no allocation in the hot path).

    mass, bias, length, jacobian, end_effector_jacobian, the cylinders' and the contacts' parts
    are views into `kinematics` (the
    kinematics kernel's output); force, plant_faults and matched are views into `time_terms` (an
    input of the derivative kernel).
    """

    kinematics: np.ndarray  # (kinematics_layout(n, n_a, n_v).size,)
    mass: np.ndarray  # (n, n) M(q) [kg m^2]
    bias: np.ndarray  # (n,) C(q, v) v + G(q) [N m]
    length: np.ndarray  # (n_v,) valve (virtual actuator) coordinates c [m]
    jacobian: np.ndarray  # (n_v, n) J_v = dc/dq per valve [m/rad]
    end_effector_jacobian: np.ndarray  # (3, n) [m/rad]
    cylinder_length: np.ndarray  # (n_a,) cylinder coordinates c_k [m]
    cylinder_jacobian: np.ndarray  # (n_a, n) J_a = dc_k/dq [m/rad]
    contact_position: np.ndarray  # (k, 3) world position of each contact frame [m]
    contact_jacobian: np.ndarray  # (k, 3, n) its linear Jacobian [m/rad]
    time_terms: np.ndarray  # (3 + (C + 1) n_v,) force, plant_faults, matched at time_terms_at
    force: np.ndarray  # (3,) external force F_d(t) [N]
    plant_faults: np.ndarray  # (C, n_v) plant fault channels at t [channel units]
    matched: np.ndarray  # (n_v,) matched disturbance f(t)
    time_terms_at: np.ndarray  # (1,) time [s] of the time terms; NaN: not yet
    sines: np.ndarray  # (K,) scratch: the matched disturbance's sinusoids at time_terms_at
    torque: np.ndarray  # (n,) generalized force [N m]
    cholesky: np.ndarray  # (n, n)
    slopes: np.ndarray  # (4, m) RK4 / BS3 slopes k1..k4, m = 2n + 2n_v (+ 2n_v with spools)
    stage: np.ndarray  # (m,) RK4 / BS3 stage state
    step_state: np.ndarray  # (5,) BS3: next step [s], accepted, rejected, failed, worst index
    error_scale: np.ndarray  # (m,) BS3 absolute-error scale (`error_scale`) [SI]
    contact_force: np.ndarray  # (k, 3) scratch: each contact's world-frame force [N]


def pivot_frame_names(robot: Robot) -> tuple[list[str], np.ndarray, np.ndarray, int]:
    """Frames the plant needs and the index of each in the exported list.

    Returns:
        (names, base_index (n_a,), rod_index (n_a,), end_effector_index).
    """
    names: list[str] = []
    base = np.full(len(robot.all_actuators), -1, dtype=np.int64)
    rod = np.full(len(robot.all_actuators), -1, dtype=np.int64)
    for i, spec in enumerate(robot.all_actuators):
        if (spec.kind in ("rotary", "motor") or spec.linkage is not None
                or spec.base_frame is None or spec.rod_frame is None):  # c from q alone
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


def error_scale(params: Plant) -> np.ndarray:
    """BS3's absolute-error scale of each state entry (m,) [SI].

    1 for q [rad] and v [rad/s], P_s for P1 and P2 [Pa]; with spool states, u_max for the spool
    position [V] and u_max omega_n for its rate [V/s]; the relief pressure for Ps [Pa].
    """
    act = params.actuators
    parts = [np.ones(2 * joint_count(params)), np.tile(act.supply_pressure, 2)]
    if params.valve.second_order:
        parts += [act.u_max, act.u_max * params.valve.natural_frequency]
    if params.supply.enabled:
        parts.append(np.array([params.supply.relief_pressure]))
    return np.concatenate(parts)


def plant_state_size(params: Plant) -> int:
    """Length of the plant state: [q, v, P1, P2] (2n + 2n_v), the spool states, then Ps if any."""
    return state_size(params.valve, joint_count(params)) + supply_state_count(params.supply)


def supply_index(params: Plant) -> int:
    """Index of the supply pressure in the plant state (meaningful with the supply model)."""
    return state_size(params.valve, joint_count(params))


def joint_count(params: Plant) -> int:
    """Number of joints n of a plant (its valves are `actuators`, n_v >= n of them)."""
    return params.disturbances.joint_viscous.shape[0]


def make_workspace(params: Plant) -> PlantWorkspace:
    """Allocate the scratch arrays for a plant once."""
    n, n_v = joint_count(params), params.actuators.area_cap.shape[0]
    k = contact_count(params.contacts)
    shapes = kinematics_shapes(n, params.cylinders.area_cap.shape[0], n_v, k)
    kinematics = np.zeros(layout_size(shapes))
    time_terms = np.zeros(layout_size(time_term_shapes(n_v)))
    size = plant_state_size(params)
    return PlantWorkspace(
        kinematics=kinematics,
        **layout_views(kinematics, shapes),
        time_terms=time_terms,
        **layout_views(time_terms, time_term_shapes(n_v)),
        time_terms_at=np.full(1, np.nan),
        sines=np.zeros(params.disturbances.matched_omega.shape[0]),
        torque=np.zeros(n),
        cholesky=np.zeros((n, n)),
        slopes=np.zeros((4, size)),
        stage=np.zeros(size),
        step_state=np.zeros(5),
        error_scale=error_scale(params),
        contact_force=np.zeros((k, 3)),
    )
