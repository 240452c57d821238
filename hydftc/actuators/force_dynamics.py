"""The actuator force dynamics of eqs. (10)-(11): dx3/dt = f1 u - f2 - f3 C_t + f.

x3 = A1 P1 - A2 P2 [N]. These are the controller's (nominal-parameter) terms; they use the
paper's plain orifice roots with every square-root argument clipped at zero, and select the
roots by the sign of the command they are evaluated for (eq. 11, R1 and R2).
"""

from __future__ import annotations

import numpy as np

from hydftc.actuators.hydraulics import actuator_volumes
from hydftc.actuators.parameters import ActuatorArrays
from hydftc.compiler.jit import per_sample_inline


@per_sample_inline
def stiffness(act: ActuatorArrays, i: int, c: float) -> tuple[float, float]:
    """Hydraulic stiffness factors (A1 beta / V1, A2 beta / V2) of actuator i at c [N/m^3]."""
    v1, v2 = actuator_volumes(act, i, c)
    return act.area_cap[i] * act.bulk_modulus[i] / v1, act.area_rod[i] * act.bulk_modulus[i] / v2


@per_sample_inline
def valve_authority(
    act: ActuatorArrays, i: int, c: float, p1: float, p2: float, positive: bool
) -> float:
    """f1 of eq. (11): force rate per volt for a command of the given sign [N/(s V)]."""
    s1, s2 = stiffness(act, i, c)
    ps, pr = act.supply_pressure[i], act.return_pressure[i]
    if positive:
        r1 = np.sqrt(max(ps - p1, 0.0))
        r2 = np.sqrt(max(p2 - pr, 0.0))
    else:
        r1 = np.sqrt(max(p1 - pr, 0.0))
        r2 = np.sqrt(max(ps - p2, 0.0))
    return act.valve_gain[i] * (s1 * r1 + s2 * r2)


@per_sample_inline
def motion_and_leakage_rate(
    act: ActuatorArrays, i: int, c: float, c_dot: float, p1: float, p2: float
) -> float:
    """f2 of eq. (11): force rate lost to piston motion and nominal leakage [N/s].

    Args:
        act: Nominal actuator parameters.
        i: Actuator index.
        c: Actuator coordinate [m].
        c_dot: Actuator velocity J_a x2 [m/s].
        p1: Chamber-1 pressure [Pa].
        p2: Chamber-2 pressure [Pa].
    """
    s1, s2 = stiffness(act, i, c)
    leak = act.leakage_nominal[i] * (p1 - p2)
    return s1 * (act.area_cap[i] * c_dot + leak) + s2 * (act.area_rod[i] * c_dot + leak)


@per_sample_inline
def leakage_regressor(act: ActuatorArrays, i: int, c: float, p1: float, p2: float) -> float:
    """f3 of eq. (11): force rate per unit leakage coefficient C_t [N/s per m^3/(s sqrt(Pa))]."""
    s1, s2 = stiffness(act, i, c)
    dp = p1 - p2
    return (s1 + s2) * np.sqrt(abs(dp)) * np.sign(dp)
