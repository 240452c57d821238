"""The plant's state derivative: rigid bodies (4) driven by hydraulic actuators (5)-(9).

State layout x = [q (n), v (n), P1 (n_v), P2 (n_v)]: joint positions [rad], joint velocities
[rad/s], chamber pressures [Pa] of each valve (then the spool states, 2 n_v, if any, then the
supply pressure Ps [Pa] with the supply model, `hydftc.actuators.supply`). Valve i
drives its cylinders (one, or a valve group of several sharing its pressure pair,
`hydftc.model.valve_groups`); a joint has one valve or several (a valve each, n_v > n).
"""

from __future__ import annotations

import numpy as np

from hydftc.actuators.cavitation import cavitating_pressure_rate
from hydftc.actuators.end_stop import end_stop_force
from hydftc.actuators.hydraulics import (
    actuator_volumes,
    leakage_flow,
    net_chamber_flows,
    signed_root,
    smooth_friction,
    valve_flows,
)
from hydftc.actuators.parameters import ActuatorArrays
from hydftc.actuators.supply import supply_pressure_rate
from hydftc.actuators.valve import deadband_command, spool_acceleration
from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.compiler.pointers import call_kernel3, call_kernel5
from hydftc.faults.channels import (
    EXTERNAL_LEAKAGE_CAP,
    EXTERNAL_LEAKAGE_ROD,
    INTERNAL_LEAKAGE,
    PUMP_WEAR,
    RELIEF_STUCK_OPEN,
    SUPPLY_DROP,
    VALVE_BIAS,
    VALVE_GAIN_LOSS,
)
from hydftc.faults.table import plant_fault_terms
from hydftc.plant.linalg import solve_spd
from hydftc.plant.parameters import PlantDescription, PlantParams, PlantWorkspace
from hydftc.scenario.contact import contact_force
from hydftc.scenario.disturbances import external_force, matched_disturbances

# `derivative_from_kinematics` and what it calls are also traced into the generated derivative
# kernel (`hydftc.plant.kernels`). All stay callable from Python.


@per_sample_inline
def plant_kinematics(params: PlantParams, work: PlantWorkspace, q: np.ndarray, v: np.ndarray):
    """Fill the workspace's M, C v + G, c, J_a and end-effector Jacobian at (q, v) [SI].

    Calls the plant's generated kinematics kernel (`hydftc.plant.kernels`); q and v must be
    C-contiguous.
    """
    call_kernel3(params.kinematics, q, v, work.kinematics)


@per_sample_inline
def update_time_terms(params: PlantParams, work: PlantWorkspace, t: float) -> None:
    """Evaluate the time-dependent disturbances at t [s] into the workspace, once per t.

    Fills work.force (3,) F_d(t) [N], work.plant_faults (C, n), the plant fault channels
    (`hydftc.faults.channels`), and work.matched (n,) f(t); RK4's two mid-point stages share t,
    so they are evaluated there once.
    """
    if work.time_terms_at[0] == t:
        return
    dist = params.disturbances
    external_force(dist, t, work.force)
    plant_fault_terms(dist.faults, t, work.plant_faults)
    matched_disturbances(dist, t, work.sines, work.matched)
    work.time_terms_at[0] = t


@per_sample_inline
def external_torque(work: PlantWorkspace, out: np.ndarray) -> None:
    """Generalized force J^T F_d (n,) [N m] of the external end-effector force in work.force."""
    jacobian = work.end_effector_jacobian
    for j in range(out.shape[0]):
        out[j] = (
            jacobian[0, j] * work.force[0] + jacobian[1, j] * work.force[1]
            + jacobian[2, j] * work.force[2]
        )


@per_sample
def contact_torque(
    params: PlantDescription, work: PlantWorkspace, v: np.ndarray, tau: np.ndarray
) -> None:
    """Add J_p^T F of every contact (`hydftc.scenario.contact`) to tau (n,) [N m].

    Each contact's force (3,) [N] is left in work.contact_force; the contact frames' positions
    and Jacobians are the workspace's kinematics. Without contact this adds nothing.
    """
    contacts = params.contacts
    for c in range(contacts.kind.shape[0]):
        force = work.contact_force[c]
        jacobian = work.contact_jacobian[c]
        contact_force(contacts, c, work.contact_position[c], jacobian, v, force)
        for j in range(tau.shape[0]):
            tau[j] += (jacobian[0, j] * force[0] + jacobian[1, j] * force[1]
                       + jacobian[2, j] * force[2])


@per_sample_inline
def plant_derivative(
    params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray,
    out: np.ndarray,
) -> None:
    """Write dx/dt of the true plant into out (2n + 2n_v,).

    Evaluates the time terms at t, then calls the plant's derivative kernel: the generated,
    bit-identical straight-line form of the generic kernels `rigid_body_terms_ws` and
    `actuator_geometry` followed by `derivative_from_kinematics` (see `hydftc.plant.kernels`).
    The kernel keeps its kinematics to itself: work's kinematics views are not updated
    (`plant_kinematics` does).

    Args:
        params: Plant parameters.
        work: Scratch arrays.
        t: Time [s].
        x: State [q (n), v (n), P1 (n_v), P2 (n_v)] (2n + 2n_v,).
        u: Valve voltages (n_v,) [V], already saturated.
        out: Derivative [v, qdd, dP1, dP2] (2n + 2n_v,).
    """
    update_time_terms(params, work, t)
    call_kernel5(params.derivative, x, u, work.time_terms, params.parameters, out)


@per_sample
def derivative_from_kinematics(
    params: PlantDescription, work: PlantWorkspace, x: np.ndarray, u: np.ndarray, out: np.ndarray,
) -> None:
    """dx/dt (2n + 2n_v, + 2n_v spool states) into out, kinematics and time terms in `work`.

    Pure arithmetic on the state, the command and the workspace (no branch on them): this is
    the function the derivative kernel is traced from. The valve model (`params.valve`) is
    structure, decided while tracing: the ideal valve without deadband adds nothing.
    """
    n, n_v = work.bias.shape[0], u.shape[0]  # joints, valves
    v = x[n : 2 * n]
    act = params.actuators
    dist = params.disturbances
    tau = work.torque
    external_torque(work, tau)
    contact_torque(params, work, v, tau)
    for j in range(n):
        tau[j] -= work.bias[j] + smooth_friction(
            v[j], dist.joint_viscous[j], dist.joint_coulomb[j], dist.joint_velocity_scale
        )
    supply = params.supply
    ps = 2 * n + 2 * n_v + (2 * n_v if params.valve.second_order else 0)  # Ps's index, if any
    demand = 0.0
    for i in range(n_v):
        p1 = x[2 * n + i]
        p2 = x[2 * n + n_v + i]
        v1, v2, flow_cap, flow_rod = _valve_cylinders(params, work, i, v, p1, p2, tau)
        out[2 * n + i], out[2 * n + n_v + i], drawn = _chamber_rates(
            act, i, v1, v2, p1, p2, flow_cap, flow_rod,
            _valve_command(params, x, u, i, 2 * n + 2 * n_v, out),
            params.orifice_transition, work.plant_faults,
            dist.matched_to_p1[i], dist.matched_to_p2[i], work.matched[i],
            params.vapour_pressure, params.cavitation_band, params.air_fraction,
            x[ps] if supply.enabled else act.supply_pressure[i],
        )
        demand += drawn
    if supply.enabled:  # structure: the ideal supply has no state
        out[ps] = supply_pressure_rate(x[ps], demand, supply, work.plant_faults[PUMP_WEAR, 0],
                                       work.plant_faults[RELIEF_STUCK_OPEN, 0])
    for j in range(n):
        out[j] = v[j]
    solve_spd(work.mass, tau, work.cholesky, out[n : 2 * n])


@per_sample
def _valve_cylinders(
    params: PlantDescription, work: PlantWorkspace, i: int, v: np.ndarray, p1: float, p2: float,
    tau: np.ndarray,
) -> tuple[float, float, float, float]:
    """The cylinders of valve i: their forces added to tau, their chambers summed.

    Each cylinder k of the valve pushes its pins with A1_k P1 - A2_k P2 less its friction,
    plus its end stop (exactly 0.0 inside the stroke), at the valve's pressures; with stiff
    lines the valve's chambers are the sums of its cylinders' (docs/assumptions.md A100).
    Which cylinders a valve has is structure (decided while tracing).

    Returns:
        (V1, V2) [m^3] and the displacement flows (sum A1_k c_dot_k, sum A2_k c_dot_k) [m^3/s].
    """
    cyl = params.cylinders
    dist = params.disturbances
    jacobian = work.cylinder_jacobian
    v1 = v2 = flow_cap = flow_rod = 0.0
    first = True
    for k in range(cyl.area_cap.shape[0]):
        if params.valve_of[k] != i:
            continue
        c_dot = 0.0
        for j in range(v.shape[0]):
            c_dot += jacobian[k, j] * v[j]
        force = cyl.area_cap[k] * p1 - cyl.area_rod[k] * p2 - smooth_friction(
            c_dot, dist.actuator_viscous[k], dist.actuator_coulomb[k],
            dist.actuator_velocity_scale,
        ) + end_stop_force(  # exactly 0.0 inside the stroke
            work.cylinder_length[k], c_dot, cyl.stroke_min[k], cyl.stroke_max[k],
            cyl.end_stop_stiffness[k], cyl.end_stop_damping[k],
        )
        for j in range(v.shape[0]):
            tau[j] += jacobian[k, j] * force
        chamber1, chamber2 = actuator_volumes(cyl, k, work.cylinder_length[k])
        if first:  # a valve of one cylinder: its own volumes and flows, bit for bit
            v1, v2 = chamber1, chamber2
            flow_cap, flow_rod = cyl.area_cap[k] * c_dot, cyl.area_rod[k] * c_dot
            first = False
        else:
            v1, v2 = v1 + chamber1, v2 + chamber2
            flow_cap += cyl.area_cap[k] * c_dot
            flow_rod += cyl.area_rod[k] * c_dot
    return v1, v2, flow_cap, flow_rod


@per_sample
def _valve_command(
    params: PlantParams, x: np.ndarray, u: np.ndarray, i: int, spools: int, out: np.ndarray
) -> float:
    """The command valve i's orifices see [V]; writes its spool rates into out if it has any.

    The ideal valve passes u[i]; the second-order spool passes its position x_s (state entry
    spools + i, rate spools + n_v + i: the spool states follow the 2n + 2n_v of the others);
    a deadband then removes its half-width (`hydftc.actuators.valve`).
    """
    n_v = u.shape[0]
    valve = params.valve
    command = u[i]
    if valve.second_order:
        command = x[spools + i]
        rate = x[spools + n_v + i]
        out[spools + i] = rate
        out[spools + n_v + i] = spool_acceleration(
            u[i], command, rate, valve.natural_frequency[i], valve.damping_ratio[i]
        )
    if valve.deadband[i] > 0.0:
        command = deadband_command(command, valve.deadband[i])
    return command


@per_sample
def _chamber_rates(
    act: ActuatorArrays, i: int, v1: float, v2: float, p1: float, p2: float, flow_cap: float,
    flow_rod: float, u: float, transition: float, faults: np.ndarray, to_p1: float,
    to_p2: float, matched: float, vapour: float, band: float, air: float, supply: float,
) -> tuple[float, float, float]:
    """Pressure rates of valve i [Pa/s] with the time terms given.

    v1, v2 are its chamber volumes [m^3], flow_cap, flow_rod its cylinders' displacement flows
    sum A1_k c_dot_k, sum A2_k c_dot_k [m^3/s] (`_valve_cylinders`).

    faults (C, n_v) are the plant fault channels (`hydftc.faults.channels`): internal leakage
    C_t and external leakage C_e of each chamber [m^3/(s sqrt(Pa))], supply drop [Pa], the
    remaining factor on the valve gain [-] and the spool null bias [V]. matched is the
    disturbance f and to_p1, to_p2 its couplings. A channel no fault acts on holds its identity
    (0, or 1 for the gain factor) and is folded out of the generated kernel. vapour, band and
    air are the cavitation parameters of each chamber's bulk modulus (vapour pressure [Pa],
    floor transition [Pa], air fraction [-], `hydftc.actuators.cavitation`). supply is the
    pressure at the valve's supply port before a supply-drop fault [Pa]: its nominal Ps, or the
    supply model's state.

    Returns:
        (dP1/dt, dP2/dt) [Pa/s] and the flow the valve draws from its supply port [m^3/s].
    """
    ret = act.return_pressure[i]
    command = u + faults[VALVE_BIAS, i]
    q1, q2 = valve_flows(
        command, p1, p2, act.valve_gain[i] * faults[VALVE_GAIN_LOSS, i],
        supply - faults[SUPPLY_DROP, i], ret, transition,
    )
    drawn = select(command >= 0.0, q1, -q2)  # through the supply port: P -> A, or P -> B
    q_leak = leakage_flow(p1, p2, act.leakage_nominal[i], faults[INTERNAL_LEAKAGE, i], transition)
    # external leakage: out of a chamber into the tank (return line), C_e root(P_i - P_r)
    q1 -= faults[EXTERNAL_LEAKAGE_CAP, i] * signed_root(p1 - ret, transition)
    q2 += faults[EXTERNAL_LEAKAGE_ROD, i] * signed_root(p2 - ret, transition)
    net1, net2 = net_chamber_flows(flow_cap, flow_rod, q1, q2, q_leak)
    beta = act.bulk_modulus[i]
    dp1 = cavitating_pressure_rate(p1, net1, v1, beta, vapour, band, air)
    dp2 = cavitating_pressure_rate(p2, net2, v2, beta, vapour, band, air)
    return dp1 + to_p1 * matched, dp2 + to_p2 * matched, drawn
