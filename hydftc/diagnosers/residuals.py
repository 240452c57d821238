"""Structured residuals of a valve-controlled manipulator from its measurements and model.

Per valve i, with the measured q, P1, P2, the command u and the declared model (nominal supply
pressure, valve gain, areas, volumes, bulk modulus, frictions), all through one state-variable
filter H (`hydftc.diagnosers.state_variable_filter`):

    r_A = H{Q1(u, P1, P2) - Q0} - A1 c_dot - V1(c) P1_dot / beta     [m^3/s]  chamber-1 balance
    r_B = -H{Q2(u, P1, P2) - Q0} + A2 c_dot - V2(c) P2_dot / beta    [m^3/s]  chamber-2 balance

with Q1, Q2 the plant's valve flows (`hydftc.actuators.hydraulics.valve_flows`), Q0 its nominal
laminar leakage (`leakage_flow`), c = c(q_f), c_dot = J_v(q_f) q_f'. Per joint j, when the load
is known (a swing leg, an arm moving freely or carrying a known force F at its end effector):

    r_F = J_v^T (A1 P1 - A2 P2 - f_a(c_dot)) + J_e^T F - M(q) q'' - C(q, q') q' - g(q) - f_j(q')

[N m], from Pinocchio's M, C, g (`hydftc.model.Robot`) and the declared frictions. A supply
pressure sensor adds r_P = H{P_s,measured} - P_s,nominal [Pa] per valve. In the healthy plant
each residual is zero up to noise and the filter's approximation (products of filtered
signals stand for the filtered products); a fault moves them along its direction
(`hydftc.diagnosers.hypotheses`). The structure follows the parity-relation literature:
Gertler, "Fault Detection and Diagnosis in Engineering Systems" (1998); Isermann (2005);
An & Sepehri's pressure-residual patterns for leakage (Int. J. Fluid Power 2005).

A valve group (several cylinders on one valve) is treated as its equivalent actuator
(`Robot.actuators`): its chambers' sums, its mean lever.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.actuators.hydraulics import (
    chamber_volumes,
    leakage_flow,
    signed_root,
    smooth_friction,
    valve_flows,
)
from hydftc.actuators.parameters import ActuatorArrays, actuator_arrays
from hydftc.compiler.jit import compiled
from hydftc.diagnosers.base import Measurements
from hydftc.diagnosers.state_variable_filter import StateVariableFilter, derivatives
from hydftc.model.robot import Robot


@compiled
def _flows_kernel(u, p1, p2, gain, supply, ret, transition, out1, out2):  # pragma: no cover
    for r in range(u.shape[0]):
        for i in range(u.shape[1]):
            out1[r, i], out2[r, i] = valve_flows(u[r, i], p1[r, i], p2[r, i], gain[i], supply[i],
                                                 ret[i], transition)


@compiled
def _leak_kernel(p1, p2, nominal, fault, ret, transition, internal, cap, rod):  # pragma: no cover
    for r in range(p1.shape[0]):
        for i in range(p1.shape[1]):
            internal[r, i] = leakage_flow(p1[r, i], p2[r, i], nominal[i], fault[i], transition)
            cap[r, i] = signed_root(p1[r, i] - ret[i], transition)
            rod[r, i] = signed_root(p2[r, i] - ret[i], transition)


@compiled
def _friction_kernel(velocity, viscous, coulomb, scale, out):  # pragma: no cover
    for r in range(velocity.shape[0]):
        for i in range(velocity.shape[1]):
            out[r, i] = smooth_friction(velocity[r, i], viscous[i], coulomb[i], scale)


def _flows(u: np.ndarray, p1: np.ndarray, p2: np.ndarray, gain: np.ndarray,
           supply: np.ndarray, ret: np.ndarray, transition: float) \
        -> tuple[np.ndarray, np.ndarray]:
    """`valve_flows` at every sample (N, n_v), per-valve parameters (n_v,) [m^3/s]."""
    out1, out2 = np.empty_like(u), np.empty_like(u)
    n_v = u.shape[1]
    _flows_kernel(u, p1, p2, np.broadcast_to(gain, n_v).astype(float),
                  np.broadcast_to(supply, n_v).astype(float), ret, float(transition), out1, out2)
    return out1, out2


def _leakages(p1: np.ndarray, p2: np.ndarray, nominal: np.ndarray, fault: np.ndarray,
              ret: np.ndarray, transition: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`leakage_flow` 1 -> 2 and root(P1 - Pr), root(P2 - Pr) at every sample (N, n_v)."""
    out = [np.empty_like(p1) for _ in range(3)]
    n_v = p1.shape[1]
    _leak_kernel(p1, p2, np.broadcast_to(nominal, n_v).astype(float),
                 np.broadcast_to(fault, n_v).astype(float), ret, float(transition), *out)
    return out[0], out[1], out[2]


def _friction(velocity: np.ndarray, viscous: np.ndarray, coulomb: np.ndarray,
              scale: float) -> np.ndarray:
    """`smooth_friction` at every row and column (R, m), per-column coefficients (m,)."""
    out = np.empty_like(velocity)
    _friction_kernel(np.ascontiguousarray(velocity), viscous, coulomb, float(scale), out)
    return out


class ResidualModel(NamedTuple):
    """The declared model the residuals use (build with `residual_model`).

    Attributes:
        actuators: Nominal valve parameters, one entry per valve (`actuator_arrays`).
        transition: Laminar transition pressure of the orifice roots [Pa].
        joint_viscous: Joint viscous friction (n,) [N m s/rad] (0 without friction).
        joint_coulomb: Joint Coulomb friction (n,) [N m].
        joint_velocity_scale: Velocity of the tanh Coulomb law [rad/s].
        actuator_viscous: Valve-actuator viscous friction (n_v,) [N s/m].
        actuator_coulomb: Valve-actuator Coulomb friction (n_v,) [N].
        actuator_velocity_scale: Velocity of the tanh Coulomb law [m/s].
        load_force: Known force on the end effector, world frame (3,) [N].
        load_rate: Rate of the known force's rise F (1 - exp(-rate t)) [1/s]; 0: constant.
    """

    actuators: ActuatorArrays
    transition: float
    joint_viscous: np.ndarray
    joint_coulomb: np.ndarray
    joint_velocity_scale: float
    actuator_viscous: np.ndarray
    actuator_coulomb: np.ndarray
    actuator_velocity_scale: float
    load_force: np.ndarray
    load_rate: float


def residual_model(
    robot: Robot, transition: float = 1.0e4, friction: bool = True,
    joint_velocity_scale: float = 1.0, actuator_velocity_scale: float = 1.0,
    load_force: np.ndarray | None = None, load_rate: float = 0.0,
) -> ResidualModel:
    """The robot's declared model for the residuals.

    Args:
        robot: The robot (URDF and hydraulic annotation).
        transition: Orifice laminar transition pressure [Pa] (the plant's default).
        friction: Whether the declared joint and actuator frictions act.
        joint_velocity_scale: tanh velocity of the joint Coulomb friction [rad/s].
        actuator_velocity_scale: tanh velocity of the actuator Coulomb friction [m/s].
        load_force: Known end-effector force (3,) [N], world frame (None: none).
        load_rate: Its rise rate [1/s] (0: constant from t = 0).
    """
    act = actuator_arrays(robot)
    scale = 1.0 if friction else 0.0
    return ResidualModel(
        act, float(transition), scale * np.asarray(robot.joint_damping, dtype=float),
        scale * np.asarray(robot.joint_coulomb, dtype=float), float(joint_velocity_scale),
        scale * act.viscous_friction, scale * act.coulomb_friction,
        float(actuator_velocity_scale),
        np.zeros(3) if load_force is None else np.asarray(load_force, dtype=float),
        float(load_rate),
    )


class Filtered(NamedTuple):
    """Filtered signals at the residual rows (R rows).

    Attributes:
        rows: Sample index of each row (R,).
        q: H q (R, n) [rad]; qd: s H q [rad/s]; qdd: s^2 H q [rad/s^2].
        p1, p2: H P1, H P2 (R, n_v) [Pa]; p1d, p2d: s H P1, s H P2 [Pa/s].
        flow1, flow2: H{Q1 - Q0}, H{Q2 - Q0} (R, n_v) [m^3/s].
        supply: H P_s,measured (R, n_v) [Pa], or None.
    """

    rows: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    p1: np.ndarray
    p1d: np.ndarray
    p2: np.ndarray
    p2d: np.ndarray
    flow1: np.ndarray
    flow2: np.ndarray
    supply: np.ndarray | None


class Kinematics(NamedTuple):
    """The robot's kinematics and dynamics at the filtered positions of the rows.

    Attributes:
        c: Actuator coordinates c(q) (R, n_v) [m]; jv: J_v (R, n_v, n) [m/rad].
        mass: M(q) (R, n, n) [kg m^2]; bias: C(q, q') q' + g(q) (R, n) [N m].
        je: Linear end-effector Jacobian (R, 3, n) [m/rad].
    """

    c: np.ndarray
    jv: np.ndarray
    mass: np.ndarray
    bias: np.ndarray
    je: np.ndarray


class Residuals(NamedTuple):
    """The structured residuals at the rows (module docstring).

    Attributes:
        time: Row times (R,) [s].
        r_a: Chamber-1 flow balance (R, n_v) [m^3/s].
        r_b: Chamber-2 flow balance (R, n_v) [m^3/s].
        r_f: Force balance (R, n) [N m].
        r_p: Supply-pressure residual (R, n_v) [Pa], or None without the sensor.
    """

    time: np.ndarray
    r_a: np.ndarray
    r_b: np.ndarray
    r_f: np.ndarray
    r_p: np.ndarray | None

    def stacked(self, force: bool = True) -> np.ndarray:
        """Columns [r_A (n_v), r_B (n_v), r_F (n, if force), r_P (n_v, if any)] (R, C)."""
        parts = [self.r_a, self.r_b] + ([self.r_f] if force else [])
        return np.hstack(parts + ([] if self.r_p is None else [self.r_p]))


def raw_flows(model: ResidualModel, meas: Measurements) -> tuple[np.ndarray, np.ndarray]:
    """The model's valve flows less its nominal leakage at every sample, (N, n_v) each [m^3/s].

    Q1 - Q0 into chamber 1, Q2 - Q0 out of chamber 2, with the nominal supply pressure.
    """
    act = model.actuators
    q1, q2 = _flows(meas.u, meas.p1, meas.p2, act.valve_gain, act.supply_pressure,
                    act.return_pressure, model.transition)
    leak = _leakages(meas.p1, meas.p2, act.leakage_nominal, np.zeros_like(act.leakage_nominal),
                     act.return_pressure, model.transition)[0]
    return q1 - leak, q2 - leak


def filter_signals(
    model: ResidualModel, filt: StateVariableFilter, meas: Measurements, rows: np.ndarray,
    flows: tuple[np.ndarray, np.ndarray] | None = None,
) -> Filtered:
    """The filtered signals and derivatives at `rows` (flows: `raw_flows`, computed if None)."""
    flow1, flow2 = raw_flows(model, meas) if flows is None else flows
    q = derivatives(filt, meas.q, 3)
    p1 = derivatives(filt, meas.p1, 2)
    p2 = derivatives(filt, meas.p2, 2)
    (f1,), (f2,) = derivatives(filt, flow1, 1), derivatives(filt, flow2, 1)
    supply = None
    if meas.supply_pressure is not None:
        supply = derivatives(filt, meas.supply_pressure, 1)[0][rows]
    return Filtered(rows, q[0][rows], q[1][rows], q[2][rows], p1[0][rows], p1[1][rows],
                    p2[0][rows], p2[1][rows], f1[rows], f2[rows], supply)


def kinematics(robot: Robot, q: np.ndarray, qd: np.ndarray) -> Kinematics:
    """`Kinematics` at each row of the filtered positions q (R, n) and velocities qd."""
    rows, n, n_v = q.shape[0], robot.n, len(robot.valve_actuators)
    c, jv = np.empty((rows, n_v)), np.empty((rows, n_v, n))
    mass, bias, je = np.empty((rows, n, n)), np.empty((rows, n)), np.empty((rows, 3, n))
    for r in range(rows):
        c[r] = robot.valve_positions(q[r])
        jv[r] = robot.valve_jacobian(q[r])
        mass[r] = robot.mass_matrix(q[r])
        bias[r] = robot.coriolis(q[r], qd[r]) + robot.gravity(q[r])
        je[r] = robot.frame_jacobian(robot.end_effector, q[r])[:3]
    return Kinematics(c, jv, mass, bias, je)


def residuals(
    model: ResidualModel, time: np.ndarray, sig: Filtered, kin: Kinematics
) -> Residuals:
    """The structured residuals from the filtered signals and the kinematics at the rows."""
    act = model.actuators
    c_dot = np.einsum("rij,rj->ri", kin.jv, sig.qd)  # (R, n_v)
    v1, v2 = chamber_volumes.py_func(  # plain arithmetic: numpy broadcasts it
        kin.c, act.mid_length, act.volume_gain * act.area_cap,
        act.volume_gain * act.area_rod, act.volume_cap, act.volume_rod,
    )
    r_a = sig.flow1 - act.area_cap * c_dot - v1 * sig.p1d / act.bulk_modulus
    r_b = -sig.flow2 + act.area_rod * c_dot - v2 * sig.p2d / act.bulk_modulus
    force = act.area_cap * sig.p1 - act.area_rod * sig.p2 - _friction(
        c_dot, model.actuator_viscous, model.actuator_coulomb, model.actuator_velocity_scale)
    t = time[sig.rows]
    rise = 1.0 - np.exp(-model.load_rate * t) if model.load_rate > 0.0 else np.ones_like(t)
    load = np.einsum("rkj,k->rj", kin.je, model.load_force) * rise[:, None]
    r_f = (np.einsum("rij,ri->rj", kin.jv, force) + load - kin.bias
           - np.einsum("rjk,rk->rj", kin.mass, sig.qdd)
           - _friction(sig.qd, model.joint_viscous, model.joint_coulomb,
                       model.joint_velocity_scale))
    r_p = None if sig.supply is None else sig.supply - act.supply_pressure
    return Residuals(t, r_a, r_b, r_f, r_p)


def chamber_faults(
    model: ResidualModel, meas: Measurements, *, internal: float | np.ndarray = 0.0,
    external_cap: float | np.ndarray = 0.0, external_rod: float | np.ndarray = 0.0,
    supply_drop: float | np.ndarray = 0.0, gain_factor: float | np.ndarray = 1.0,
    bias: float | np.ndarray = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """What plant faults of these sizes add to (r_A, r_B) before filtering, (N, n_v) each.

    The plant's chamber balance with the faults (`hydftc.plant.dynamics._chamber_rates`: the
    same flow laws with the faulted bias, gain and supply, internal leakage C_t root(P1 - P2),
    external leakage C_e root(P_i - P_r)) against the model's: r_A gains Q1 - Q1,faulty +
    leakages out of chamber 1, r_B gains Q2,faulty - Q2 + leakages out of chamber 2.

    Args:
        model: The declared model.
        meas: Measurements (the flows are evaluated at the measured pressures and command).
        internal: C_t per valve [m^3/(s sqrt(Pa))].
        external_cap: C_e of chamber 1 [m^3/(s sqrt(Pa))].
        external_rod: C_e of chamber 2 [m^3/(s sqrt(Pa))].
        supply_drop: Supply drop [Pa].
        gain_factor: Remaining factor on the valve gain [-].
        bias: Spool null bias [V].
    """
    act = model.actuators
    ret, tr = act.return_pressure, model.transition
    q1, q2 = _flows(meas.u, meas.p1, meas.p2, act.valve_gain, act.supply_pressure, ret, tr)
    f1, f2 = _flows(meas.u + bias, meas.p1, meas.p2, act.valve_gain * gain_factor,
                    act.supply_pressure - supply_drop, ret, tr)
    leak, root_cap, root_rod = _leakages(meas.p1, meas.p2, np.zeros_like(ret),
                                         np.broadcast_to(internal, ret.shape), ret, tr)
    d_a = q1 - f1 + leak + external_cap * root_cap
    d_b = f2 - q2 - leak + external_rod * root_rod
    return d_a, d_b
