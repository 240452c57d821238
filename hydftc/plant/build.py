"""Assemble a plant description from a loaded robot: parameters and kinematic tree."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hydftc.actuators.cavitation import AIR_FRACTION, CAVITATION_BAND, VAPOUR_PRESSURE
from hydftc.actuators.parameters import ActuatorArrays, cylinder_arrays
from hydftc.actuators.supply import SupplyModel, ideal_supply
from hydftc.actuators.valve import ValveDynamics, ideal_valves
from hydftc.model.robot import Robot
from hydftc.model.tree import export_tree, scaled_masses
from hydftc.plant.parameters import PlantDescription, pivot_frame_names
from hydftc.scenario.contact import make_contacts
from hydftc.scenario.disturbances import Disturbances


def build_plant(
    robot: Robot,
    actuators: ActuatorArrays,
    disturbances: Disturbances,
    mass_scale: np.ndarray | None = None,
    orifice_transition: float = 1.0e4,
    pressure_tolerance: float = 4.0e6,
    stop_at_limit: bool = False,
    valves: ValveDynamics | None = None,
    cylinders: ActuatorArrays | None = None,
    vapour_pressure: float = VAPOUR_PRESSURE,
    cavitation_band: float = CAVITATION_BAND,
    air_fraction: float = AIR_FRACTION,
    supply: SupplyModel | None = None,
    cavitation: bool = True,
    contacts: Sequence[Mapping[str, Any]] = (),
) -> PlantDescription:
    """Assemble the plant's description from a loaded robot (`compile_plant` compiles it).

    Args:
        robot: The loaded robot (Pinocchio model + actuator specs).
        actuators: Valve arrays (`actuator_arrays`, possibly with true-plant mismatch applied).
        disturbances: Disturbances and faults acting on the plant.
        mass_scale: Factor on each body's mass and inertia (n,) [-]; None for 1.
        orifice_transition: Regularisation pressure of the orifice roots [Pa].
        pressure_tolerance: Allowed excursion above Ps before the run stops [Pa].
        stop_at_limit: Stop the run when an actuator passes an end of its stroke.
        valves: Valve dynamics (`hydftc.actuators.valve`); None for the paper's ideal valves.
        cylinders: Arrays of every cylinder (`cylinder_arrays`, n_a entries); None: `actuators`
            itself where every valve has one cylinder (so that a change made to `actuators`
            reaches the plant's pistons as well), else the robot's `cylinder_arrays`.
        vapour_pressure: The chambers' pressure floor, absolute [Pa] (`actuators.cavitation`).
        cavitation_band: Width of the floor's transition [Pa].
        air_fraction: Entrained air volume fraction at atmospheric pressure [-].
        supply: The supply model (`hydftc.actuators.supply`); None for the paper's ideal one.
        cavitation: False: the paper's chambers, which do not cavitate (their floor at -inf,
            docs/assumptions.md A158); the pressure check's lower bound is then Pr - tol.
        contacts: Resolved `[[contact]]` entries (`hydftc.scenario.contact`); their frames
            must exist (`check_contact_frames` says which do).
    """
    if cylinders is None:
        single = all(len(group) == 1 for group in robot.valve_groups.members)
        cylinders = actuators if single else cylinder_arrays(robot)
    names, base, rod, ee = pivot_frame_names(robot)
    frames = [entry["frame"] for entry in contacts]
    contact_frame = np.arange(len(names), len(names) + len(frames), dtype=np.int64)
    tree = export_tree(robot.model, names + frames)
    if mass_scale is not None:
        tree = scaled_masses(tree, np.asarray(mass_scale, dtype=float))
    return PlantDescription(
        tree=tree,
        actuators=actuators,
        cylinders=cylinders,
        valve_of=np.array(robot.valve_groups.valve_of, dtype=np.int64),
        valve_weight=np.array(robot.valve_groups.weight, dtype=float),
        base_frame=base,
        rod_frame=rod,
        end_effector_frame=ee,
        disturbances=disturbances,
        orifice_transition=float(orifice_transition),
        pressure_tolerance=float(pressure_tolerance),
        vapour_pressure=float(vapour_pressure) if cavitation else -np.inf,
        cavitation_band=float(cavitation_band),
        air_fraction=float(air_fraction),
        valve=valves if valves is not None else ideal_valves(len(robot.valve_actuators)),
        supply=supply if supply is not None else ideal_supply(),
        contacts=make_contacts(contacts, contact_frame,
                               np.array([robot.model.getFrameId(f) for f in frames],
                                        dtype=np.int64)),
        stop_at_limit=bool(stop_at_limit),
    )
