"""Valve flow, internal leakage and chamber pressure dynamics: eqs. (5)-(9) of the paper.

Orifice roots. The orifice equation Q = k sqrt(dp) has an infinite slope at dp = 0, which makes
the pressure dynamics non-Lipschitz (and an explicit integrator ring) whenever a chamber pressure
reaches the pressure of the port it is connected to. The plant therefore uses the regularised
signed root of Modelica/Simscape practice,

    root(dp) = dp / (dp^2 + dp_t^2)^(1/4),

which equals sign(dp) sqrt(|dp|) to a relative 2.5e-5 for |dp| > 100 dp_t, is linear (laminar)
for |dp| << dp_t, and keeps its sign: a chamber above supply pressure pushes oil back into the
supply line, a chamber below return pressure draws oil from the return line. Pressures are thus
kept near [Pr, Ps] by the physics itself; they are not clamped. The controller side uses the
paper's plain roots with their arguments clipped at zero (see `controllers`).
The true plant's chambers cavitate: their bulk modulus is `hydftc.actuators.cavitation`'s.
"""

from __future__ import annotations

import numpy as np

from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample_inline, per_sample_scalar


@per_sample_scalar
def signed_root(dp: float, transition: float) -> float:
    """Regularised sign(dp) sqrt(|dp|) [sqrt(Pa)].

    Args:
        dp: Pressure drop [Pa].
        transition: Laminar transition pressure dp_t [Pa] (> 0).
    """
    # (dp^2 + dp_t^2)^(1/4) as two square roots: within an ulp of pow's value at a fraction of
    # its cost (pow was a quarter of the closed loop's time, A96)
    return dp / np.sqrt(np.sqrt(dp * dp + transition * transition))


@per_sample_scalar
def valve_flows(
    u: float,
    p1: float,
    p2: float,
    valve_gain: float,
    supply: float,
    ret: float,
    transition: float,
) -> tuple[float, float]:
    """Flows of a critically-centred 4/3 servo valve, eqs. (8)-(9).

    Args:
        u: Valve voltage [V]; u >= 0 connects chamber 1 to supply and chamber 2 to return.
        p1: Chamber-1 pressure [Pa].
        p2: Chamber-2 pressure [Pa].
        valve_gain: k_q k_u [m^3/(s V sqrt(Pa))].
        supply: Supply pressure Ps [Pa].
        ret: Return pressure Pr [Pa].
        transition: Orifice laminar transition pressure [Pa].

    Returns:
        (Q1, Q2): flow into chamber 1 and flow out of chamber 2 [m^3/s].
    """
    forward = u >= 0.0  # branch-free, so that the plant's derivative can be traced
    r1 = signed_root(select(forward, supply - p1, p1 - ret), transition)
    r2 = signed_root(select(forward, p2 - ret, supply - p2), transition)
    gain = valve_gain * u
    return gain * r1, gain * r2


@per_sample_scalar
def leakage_flow(
    p1: float, p2: float, nominal: float, fault: float, transition: float
) -> float:
    """Internal leakage from chamber 1 to chamber 2, eq. (7) [m^3/s].

    Args:
        p1: Chamber-1 pressure [Pa].
        p2: Chamber-2 pressure [Pa].
        nominal: Laminar coefficient C0 [m^3/(s Pa)].
        fault: Turbulent fault coefficient C_t [m^3/(s sqrt(Pa))].
        transition: Orifice laminar transition pressure [Pa].
    """
    dp = p1 - p2
    return nominal * dp + fault * signed_root(dp, transition)


@per_sample_scalar
def chamber_volumes(
    c: float, mid_length: float, area_cap: float, area_rod: float, volume_cap: float,
    volume_rod: float,
) -> tuple[float, float]:
    """Chamber volumes following the piston, V1 = V01 + A1 x, V2 = V02 - A2 x [m^3].

    Args:
        c: Actuator coordinate (pin-to-pin length) [m].
        mid_length: Coordinate at mid-stroke, where V1 = V01 and V2 = V02 [m].
        area_cap: A1 [m^2].
        area_rod: A2 [m^2].
        volume_cap: V01 [m^3].
        volume_rod: V02 [m^3].
    """
    x = c - mid_length
    return volume_cap + area_cap * x, volume_rod - area_rod * x


@per_sample_inline
def actuator_volumes(act, i: int, c: float) -> tuple[float, float]:
    """Chamber volumes (V1, V2) [m^3] of actuator i of `act` (ActuatorArrays) at coordinate c.

    A hydraulic motor (volume_gain 0) has constant volumes; the product volume_gain * area is
    exact for the others (volume_gain 1), so their volumes are those of `chamber_volumes`.
    """
    return chamber_volumes(
        c, act.mid_length[i], act.volume_gain[i] * act.area_cap[i],
        act.volume_gain[i] * act.area_rod[i], act.volume_cap[i], act.volume_rod[i],
    )


@per_sample_scalar
def pressure_rates(
    c_dot: float,
    v1: float,
    v2: float,
    q1: float,
    q2: float,
    q_leak: float,
    area_cap: float,
    area_rod: float,
    bulk_modulus: float,
) -> tuple[float, float]:
    """Chamber pressure rates without modelling errors, eq. (6) [Pa/s].

    Args:
        c_dot: Actuator velocity [m/s]; positive extends (chamber 1 grows).
        v1: Chamber-1 volume [m^3].
        v2: Chamber-2 volume [m^3].
        q1: Flow into chamber 1 [m^3/s].
        q2: Flow out of chamber 2 [m^3/s].
        q_leak: Internal leakage 1 -> 2 [m^3/s].
        area_cap: A1 [m^2].
        area_rod: A2 [m^2].
        bulk_modulus: beta_e [Pa].
    """
    return displacement_pressure_rates(
        area_cap * c_dot, area_rod * c_dot, v1, v2, q1, q2, q_leak, bulk_modulus
    )


@per_sample_scalar
def displacement_pressure_rates(
    flow_cap: float, flow_rod: float, v1: float, v2: float, q1: float, q2: float,
    q_leak: float, bulk_modulus: float,
) -> tuple[float, float]:
    """Chamber pressure rates of eq. (6) from the pistons' displacement flows [Pa/s].

    Args:
        flow_cap: Flow the pistons' cap sides sweep, A1 c_dot (a valve group: sum A1_k c_dot_k)
            [m^3/s]; positive extends.
        flow_rod: Flow the annuli sweep, A2 c_dot (sum A2_k c_dot_k) [m^3/s].
        v1: Chamber-1 volume [m^3].
        v2: Chamber-2 volume [m^3].
        q1: Flow into chamber 1 [m^3/s].
        q2: Flow out of chamber 2 [m^3/s].
        q_leak: Internal leakage 1 -> 2 [m^3/s].
        bulk_modulus: beta_e [Pa].
    """
    net1, net2 = net_chamber_flows(flow_cap, flow_rod, q1, q2, q_leak)
    return bulk_modulus / v1 * net1, bulk_modulus / v2 * net2


@per_sample_scalar
def net_chamber_flows(
    flow_cap: float, flow_rod: float, q1: float, q2: float, q_leak: float
) -> tuple[float, float]:
    """Net flows into chambers 1 and 2 [m^3/s]: what compresses their oil in eq. (6).

    Args:
        flow_cap: The pistons' cap-side displacement flow (positive extends) [m^3/s].
        flow_rod: Their rod-side displacement flow [m^3/s].
        q1: Flow into chamber 1 [m^3/s].
        q2: Flow out of chamber 2 [m^3/s].
        q_leak: Internal leakage 1 -> 2 [m^3/s].
    """
    return -flow_cap - q_leak + q1, flow_rod + q_leak - q2


SIGN_SATURATION = 20.0  # |z| beyond which tanh(z) rounds to +-1 (no overflow in exp(-2 |z|))


@per_sample_scalar
def smooth_sign(z: float) -> float:
    """tanh(z) [-] from one exponential: sign(z) (1 - e) / (1 + e), e = exp(-2 |z|).

    Within 2.3e-16 of tanh (absolute) for every z, and cheaper: libm's tanh (through expm1) was an
    eighth of the closed loop's time (docs/assumptions.md A96). Branch-free, so it can be traced.
    """
    positive = z >= 0.0
    size = select(positive, z, -z)
    e = np.exp(-2.0 * select(size < SIGN_SATURATION, size, SIGN_SATURATION))
    return select(positive, 1.0, -1.0) * ((1.0 - e) / (1.0 + e))


@per_sample_scalar
def smooth_friction(velocity: float, viscous: float, coulomb: float, scale: float) -> float:
    """Viscous plus tanh-smoothed Coulomb friction (Assumption 1).

    Args:
        velocity: Sliding velocity [m/s or rad/s].
        viscous: Viscous coefficient [N s/m or N m s/rad].
        coulomb: Coulomb level [N or N m].
        scale: Velocity at which tanh reaches 0.76 of the Coulomb level [m/s or rad/s].
    """
    return viscous * velocity + coulomb * smooth_sign(velocity / scale)
