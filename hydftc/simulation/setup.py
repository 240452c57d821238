"""Everything a run needs, built from a resolved scenario configuration."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from hydftc.actuators.parameters import ActuatorArrays, actuator_arrays, cylinder_arrays
from hydftc.actuators.supply import SupplyModel, ideal_supply
from hydftc.actuators.valve import ValveDynamics, ideal_valves
from hydftc.controllers.allocation import allocated_forces
from hydftc.core.errors import ConfigError
from hydftc.core.schema import per_joint
from hydftc.faults import Fault, fault_table, parse_faults, quiet_table
from hydftc.model.robot import Robot, load_robot
from hydftc.plant.build import build_plant
from hydftc.plant.parameters import PlantDescription
from hydftc.scenario.contact import check_contact_frames
from hydftc.scenario.disturbances import Disturbances, matched_coupling
from hydftc.scenario.feasibility import check_feasible
from hydftc.scenario.profiles import PROFILE_CODES
from hydftc.scenario.reference import Reference, reference_at
from hydftc.scenario.reference_kinds import reference_kinds
from hydftc.simulation.config import check_reference_range, reference_check_times


class Scenario(NamedTuple):
    """A scenario ready to simulate.

    Attributes:
        config: The resolved configuration it was built from.
        robot: The loaded robot (nominal parameters).
        plant: The true plant (mismatch, disturbances and faults applied), as data
            (`hydftc.plant.compile_plant` compiles it; `simulate` does).
        model: The controller's nominal plant (no disturbances, no faults), as data.
        reference: Desired joint trajectory.
        initial_state: x0 = [q, v, P1, P2] (4n,), then x_s = x_s' = 0 (2n) with the
            second-order spool (`hydftc.actuators.valve`), then the nominal Ps with the supply
            model (`hydftc.actuators.supply`).
        faults: The parsed `[[faults]]` (what the plant and the sensors carry).
    """

    config: dict
    robot: Robot
    plant: PlantDescription
    model: PlantDescription
    reference: Reference
    initial_state: np.ndarray
    faults: tuple[Fault, ...] = ()


def build_reference(config: dict, joint_names: Sequence[str]) -> Reference:
    """The `[reference]` section as a `Reference` (any kind), joints in q order."""
    return reference_kinds.build(config["reference"], joint_names)


def build_disturbances(
    config: dict, robot: Robot, actuators: ActuatorArrays, faults: tuple[Fault, ...]
) -> Disturbances:
    """The `[disturbances]` section and the parsed faults as compiled arrays."""
    d = config["disturbances"]
    n_v = len(robot.valve_actuators)
    matched = d["matched"]
    amplitudes = np.atleast_1d(np.asarray(matched["amplitudes"], dtype=float))
    periods = np.atleast_1d(np.asarray(matched["periods"], dtype=float))
    if amplitudes.shape != periods.shape:
        raise ConfigError(
            f"disturbances.matched.amplitudes has {amplitudes.size} values but "
            f"disturbances.matched.periods has {periods.size}; they must pair up"
        )
    to_p1, to_p2 = matched_coupling(
        matched["interpretation"], actuators.area_cap, actuators.area_rod
    )
    joint_on = 1.0 if d["joint_friction"] else 0.0
    act_on = 1.0 if d["actuator_friction"] else 0.0
    cylinders = cylinder_arrays(robot)  # friction acts on each cylinder's own rod
    return Disturbances(
        joint_viscous=joint_on * np.asarray(robot.joint_damping, dtype=float),
        joint_coulomb=joint_on * np.asarray(robot.joint_coulomb, dtype=float),
        joint_velocity_scale=float(d["joint_velocity_scale"]),
        actuator_viscous=act_on * cylinders.viscous_friction,
        actuator_coulomb=act_on * cylinders.coulomb_friction,
        actuator_velocity_scale=float(d["actuator_velocity_scale"]),
        force=np.asarray(d["external_force"], dtype=float),
        force_kind=PROFILE_CODES[d["external_force_profile"]],
        force_onset=float(d["external_force_onset"]),
        force_rate=float(d["external_force_rate"]),
        matched_amplitude=np.tile(amplitudes, (n_v, 1)),
        matched_omega=2.0 * np.pi / periods,
        matched_phase=np.zeros(periods.size),
        matched_to_p1=to_p1,
        matched_to_p2=to_p2,
        faults=fault_table(faults, robot),
    )


def quiet(dist: Disturbances) -> Disturbances:
    """The same disturbance layout with every element switched off (the nominal model's).

    The faults keep their layout with zero magnitudes, so the nominal model shares the true
    plant's generated kernels.
    """
    zero: dict[str, Any] = {
        name: np.zeros_like(value) if isinstance(value, np.ndarray) else value
        for name, value in dist._asdict().items()
    }
    zero["force_kind"] = PROFILE_CODES["none"]
    zero["faults"] = quiet_table(dist.faults)
    return Disturbances(**zero)


def initial_state(config: dict, robot: Robot, reference: Reference) -> np.ndarray:
    """x0: on the reference position, at its velocity (or at rest), pressures holding gravity.

    The chamber-2 pressure is set to mid-range (Ps + Pr) / 2 and chamber 1 to the pressure that
    makes A1 P1 - A2 P2 balance gravity through J_a, clipped to [Pr, Ps].
    """
    n = robot.n
    qd, qd_dot, qd_ddot = np.zeros(n), np.zeros(n), np.zeros(n)
    reference_at(reference, 0.0, qd, qd_dot, qd_ddot)
    v0 = qd_dot if config["simulation"]["initial_velocity"] == "reference" else np.zeros(n)
    act = actuator_arrays(robot)
    force = allocated_forces(robot.valve_jacobian(qd), act, robot.gravity(qd))
    p2 = 0.5 * (act.supply_pressure + act.return_pressure)
    p1 = np.clip((force + act.area_rod * p2) / act.area_cap, act.return_pressure,
                 act.supply_pressure)
    return np.concatenate([qd, v0, p1, p2])


def build_valves(config: dict, n: int) -> ValveDynamics:
    """The `[valve]` section: the true plant's valve dynamics."""
    valve = config["valve"]
    return ValveDynamics(
        second_order=valve["model"] == "second_order",
        natural_frequency=per_joint("valve.natural_frequency", valve["natural_frequency"], n),
        damping_ratio=per_joint("valve.damping_ratio", valve["damping_ratio"], n),
        deadband=per_joint("valve.deadband", valve["deadband"], n),
    )


SUPPLY_FAULTS = ("pump_wear", "relief_stuck_open")
"""Fault types that act on the supply model (refused with the ideal supply)."""


def build_supply(config: dict, robot: Robot, faults: tuple[Fault, ...]) -> SupplyModel:
    """The `[supply]` section: the ideal supply, or the pump model of every valve's supply.

    The pump model starts at the nominal Ps; all valves must share one Ps (one supply).
    """
    supply = config["supply"]
    used = sorted({f.type for f in faults} & set(SUPPLY_FAULTS))
    if supply["model"] == "ideal":
        if used:
            raise ConfigError(f"faults of type {', '.join(used)} act on the supply model: set "
                              'supply.model = "pump" (the ideal supply has no pump or relief)')
        return ideal_supply()
    pressures = {spec.supply_pressure for spec in robot.valve_actuators}
    returns = {spec.return_pressure for spec in robot.valve_actuators}
    if len(pressures) > 1 or len(returns) > 1:
        shown = ", ".join(f"{p:g}" for p in sorted(pressures | returns))
        raise ConfigError(
            f'supply.model = "pump" feeds every valve of {robot.path.name} from one supply, '
            f"but their <hydftc:supply> pressures differ ({shown} Pa)"
        )
    bulk = robot.valve_actuators[0].bulk_modulus
    return SupplyModel(
        enabled=True, pump_flow=supply["pump_displacement"] * supply["pump_speed"],
        relief_pressure=supply["relief_pressure"], relief_gain=supply["relief_gain"],
        precharge=supply["accumulator_precharge"],
        accumulator_volume=supply["accumulator_volume"],
        polytropic_exponent=supply["polytropic_exponent"], line_volume=supply["line_volume"],
        bulk_modulus=bulk, return_pressure=returns.pop(), initial_pressure=pressures.pop(),
    )


def build_scenario(config: dict, robot: Robot | None = None) -> Scenario:
    """Assemble plant, nominal model, reference and x0 from a config.

    `robot` is the config's robot if already loaded (loading checks take seconds), else None.
    """
    robot = robot if robot is not None else load_robot(config["robot"]["urdf"])
    sim = config["simulation"]
    mismatch = config["mismatch"]
    true_act = actuator_arrays(
        robot, mismatch["bulk_modulus_scale"], mismatch["valve_gain_scale"]
    )
    faults = parse_faults(config["faults"])
    dist = build_disturbances(config, robot, true_act, faults)
    common = {
        "orifice_transition": sim["orifice_transition"],
        "pressure_tolerance": sim["pressure_tolerance"],
        "vapour_pressure": sim["vapour_pressure"],
        "cavitation_band": sim["cavitation_band"],
        "air_fraction": sim["air_fraction"],
        "cavitation": sim["cavitation"],
        "stop_at_limit": sim["on_limit"] == "stop",
    }
    valves = build_valves(config, len(robot.valve_actuators))
    contacts = config.get("contact", [])
    check_contact_frames(contacts, [f.name for f in robot.model.frames], robot.path.name)
    plant = build_plant(
        robot, true_act, dist, per_joint("mismatch.mass_scale", mismatch["mass_scale"], robot.n),
        **common, valves=valves, supply=build_supply(config, robot, faults), contacts=contacts,
    )
    model = build_plant(robot, actuator_arrays(robot), quiet(dist), None, **common,
                        valves=ideal_valves(len(robot.valve_actuators)))  # the controller's static
    # valves, and no contact: the controllers never know the contact forces
    reference = build_reference(config, robot.joint_names)
    x0 = initial_state(config, robot, reference)
    if valves.second_order:  # spool at rest at its null
        x0 = np.concatenate([x0, np.zeros(2 * len(robot.valve_actuators))])
    if plant.supply.enabled:  # the supply starts at its nominal pressure
        x0 = np.concatenate([x0, [plant.supply.initial_pressure]])
    check_reference_range(config, reference, robot.joint_names, robot.q_min, robot.q_max,
                          robot.path.name)
    check_feasible(reference, robot, true_act, reference_check_times(config, reference), "")
    return Scenario(config, robot, plant, model, reference, x0, faults)
