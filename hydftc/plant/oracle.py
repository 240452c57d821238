"""The oracle plant derivative: Pinocchio for the rigid bodies, the same hydraulics kernels.

Readable, slow and independent of the compiled tree: it is the oracle the compiled
`plant_derivative` is checked against, and the plant of the "oracle" backend.
"""

from __future__ import annotations

import numpy as np

from hydftc.actuators.cavitation import cavitating_pressure_rate
from hydftc.actuators.end_stop import end_stop_force
from hydftc.actuators.hydraulics import (
    leakage_flow,
    net_chamber_flows,
    signed_root,
    smooth_friction,
    valve_flows,
)
from hydftc.actuators.parameters import KIND_ROTARY
from hydftc.actuators.supply import supply_pressure_rate
from hydftc.actuators.valve import deadband_command, spool_acceleration
from hydftc.faults.channels import PUMP_WEAR, RELIEF_STUCK_OPEN, VALVE_BIAS
from hydftc.faults.table import channel_value
from hydftc.model.robot import Robot
from hydftc.plant.parameters import Plant, PlantWorkspace
from hydftc.scenario.contact import contact_count, contact_force
from hydftc.scenario.profiles import profile_value


def _valve_commands(
    valves, x: np.ndarray, u: np.ndarray, out: np.ndarray, spools: int
) -> np.ndarray:
    """The commands the orifices see (n_v,) [V]; the spool rates into out[spools:] if any."""
    n = u.shape[0]
    command = np.array(u, dtype=float)
    if valves.second_order:
        command = x[spools : spools + n].copy()
        out[spools : spools + n] = x[spools + n : spools + 2 * n]
        out[spools + n : spools + 2 * n] = [
            spool_acceleration(u[i], x[spools + i], x[spools + n + i],
                               valves.natural_frequency[i], valves.damping_ratio[i])
            for i in range(n)
        ]  # fmt: skip
    return np.array([deadband_command(command[i], valves.deadband[i])
                     if valves.deadband[i] > 0.0 else command[i] for i in range(n)])  # fmt: skip


def oracle_derivative(
    robot: Robot, params: Plant, work: PlantWorkspace, t: float, x: np.ndarray,
    u: np.ndarray,
) -> np.ndarray:
    """dx/dt (2n + 2n_v, + 2n_v spool states) of the plant with Pinocchio (Robot API).

    Args:
        robot: The loaded robot (its Pinocchio model must match params.tree).
        params: Plant parameters (hydraulics, disturbances).
        work: Scratch arrays; work.cylinder_length is overwritten.
        t: Time [s].
        x: State [q (n), v (n), P1 (n_v), P2 (n_v)] (2n + 2n_v,).
        u: Valve voltages (n_v,) [V].
    """
    n, n_v = robot.n, len(robot.valve_actuators)
    end = 2 * n + 2 * n_v  # the spool states follow
    q, v = x[:n], x[n : 2 * n]
    p1, p2 = x[2 * n : 2 * n + n_v], x[2 * n + n_v : end]
    out = np.zeros(x.shape[0])
    u = _valve_commands(params.valve, x, u, out, end)
    dist = params.disturbances
    jac = robot.all_actuator_jacobian(q)  # (n_a, n)
    # The plant's actuator coordinate is the joint angle itself for a rotary actuator (its
    # mid_length is the mid-range angle); Robot.all_actuator_positions measures it from mid-range.
    cyl = params.cylinders
    c = work.cylinder_length
    c[:] = np.where(cyl.kind == KIND_ROTARY, q[cyl.joint],
                    robot.all_actuator_positions(q))  # (n_a,)
    c_dot = jac @ v  # (n_a,)
    force = dist.force * profile_value(dist.force_kind, dist.force_onset, 1.0, dist.force_rate, t)
    ee_jacobian = robot.frame_jacobian(robot.end_effector, q)[:3]
    friction_joint = np.array([
        smooth_friction(v[j], dist.joint_viscous[j], dist.joint_coulomb[j],
                        dist.joint_velocity_scale) for j in range(n)
    ])
    friction_act = np.array([
        smooth_friction(c_dot[k], dist.actuator_viscous[k], dist.actuator_coulomb[k],
                        dist.actuator_velocity_scale) for k in range(len(c))
    ])
    stops = np.array([
        end_stop_force(c[k], c_dot[k], cyl.stroke_min[k], cyl.stroke_max[k],
                       cyl.end_stop_stiffness[k], cyl.end_stop_damping[k]) for k in range(len(c))
    ])
    valve = np.array(robot.valve_groups.valve_of)  # (n_a,): each cylinder at its valve's pressures
    piston = cyl.area_cap * p1[valve] - cyl.area_rod * p2[valve] - friction_act + stops
    tau = (jac.T @ piston + ee_jacobian.T @ force + _contact_torque(robot, params, q, v)
           - friction_joint - robot.coriolis(q, v) - robot.gravity(q))
    # a valve's chambers are its cylinders' summed (stiff lines, docs/assumptions.md A100)
    gain = cyl.volume_gain * (c - cyl.mid_length)  # (n_a,): 0 for a motor's constant volumes
    v1 = np.bincount(valve, cyl.volume_cap + cyl.area_cap * gain, minlength=n_v)  # (n_v,)
    v2 = np.bincount(valve, cyl.volume_rod - cyl.area_rod * gain, minlength=n_v)  # (n_v,)
    flow_cap = np.bincount(valve, cyl.area_cap * c_dot, minlength=n_v)  # (n_v,)
    flow_rod = np.bincount(valve, cyl.area_rod * c_dot, minlength=n_v)  # (n_v,)
    supply = params.supply
    ps = end + (2 * n_v if params.valve.second_order else 0)  # the supply pressure's index
    port = np.full(n_v, x[ps]) if supply.enabled else params.actuators.supply_pressure
    rates = np.array([
        _pressure_rates(params, i, t, v1[i], v2[i], p1[i], p2[i], flow_cap[i], flow_rod[i],
                        u[i], port[i])
        for i in range(n_v)
    ])  # (n_v, 3): dP1, dP2, the flow drawn from the supply
    qdd = np.linalg.solve(robot.mass_matrix(q), tau)
    out[:end] = np.concatenate([v, qdd, rates[:, 0], rates[:, 1]])
    if supply.enabled:
        wear, stuck = (channel_value(dist.faults, code, 0, t)
                       for code in (PUMP_WEAR, RELIEF_STUCK_OPEN))
        out[ps] = supply_pressure_rate(x[ps], float(np.sum(rates[:, 2])), supply, wear, stuck)
    return out


def _contact_torque(robot: Robot, params: Plant, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """J_p^T F (n,) [N m] of every contact, its frame's placement and Jacobian by Pinocchio."""
    contacts = params.contacts
    law = getattr(contact_force, "py_func", contact_force)  # the law itself, in Python
    tau, force = np.zeros(robot.n), np.zeros(3)
    for c in range(contact_count(contacts)):
        name = robot.model.frames[int(contacts.model_frame[c])].name
        jacobian = robot.frame_jacobian(name, q)[:3]  # (3, n)
        law(contacts, c, robot.frame_position(name, q), jacobian, v, force)
        tau += jacobian.T @ force
    return tau


def _pressure_rates(
    params: Plant, i: int, t: float, v1: float, v2: float, p1: float, p2: float,
    flow_cap: float, flow_rod: float, u: float, supply: float,
) -> tuple[float, float, float]:
    """Chamber pressure rates of valve i [Pa/s], eqs. (5)-(9), faults and matched term.

    supply is the pressure at its supply port [Pa] (nominal Ps, or the supply model's state); the
    third value returned is the flow the valve draws from that port [m^3/s].

    v1, v2 are its chamber volumes [m^3], flow_cap, flow_rod its pistons' displacement flows
    [m^3/s].

    Composed in Python from the scalar hydraulics kernels (numba calls with NamedTuple arguments
    cost ~0.4 ms each from Python). The plant fault channels (`hydftc.faults.channels`, in
    CHANNELS order) are evaluated one by one.
    """
    act, dist = params.actuators, params.disturbances
    transition = params.orifice_transition
    leak, leak_cap, leak_rod, drop, gain_factor, bias = (
        channel_value(dist.faults, code, i, t) for code in range(VALVE_BIAS + 1)
    )
    ret = act.return_pressure[i]
    matched = float(np.sum(dist.matched_amplitude[i] * np.sin(
        dist.matched_omega * t + dist.matched_phase)))
    q1, q2 = valve_flows(u + bias, p1, p2, act.valve_gain[i] * gain_factor, supply - drop, ret,
                         transition)
    drawn = q1 if u + bias >= 0.0 else -q2
    q_leak = leakage_flow(p1, p2, act.leakage_nominal[i], leak, transition)
    q1 -= leak_cap * signed_root(p1 - ret, transition)
    q2 += leak_rod * signed_root(p2 - ret, transition)
    cavitation = (act.bulk_modulus[i], params.vapour_pressure, params.cavitation_band,
                  params.air_fraction)
    net1, net2 = net_chamber_flows(flow_cap, flow_rod, q1, q2, q_leak)
    dp1 = cavitating_pressure_rate(p1, net1, v1, *cavitation)
    dp2 = cavitating_pressure_rate(p2, net2, v2, *cavitation)
    return dp1 + dist.matched_to_p1[i] * matched, dp2 + dist.matched_to_p2[i] * matched, drawn
