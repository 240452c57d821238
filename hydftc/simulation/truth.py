"""The true lumped disturbances the observers estimate, from the plant's exact derivative."""

from __future__ import annotations

import numpy as np

from hydftc.actuators.force_dynamics import motion_and_leakage_rate, valve_authority
from hydftc.compiler.jit import per_sample
from hydftc.plant.dynamics import plant_derivative, plant_kinematics
from hydftc.plant.linalg import solve_spd
from hydftc.plant.parameters import PlantParams, PlantWorkspace


@per_sample
def lumped_disturbances(
    plant: PlantParams, plant_work: PlantWorkspace, model: PlantParams,
    model_work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray, xdot: np.ndarray,
    x4: np.ndarray, x5: np.ndarray,
) -> None:
    """x4 (15) and x5 (16) as the nominal model sees them, at state x under command u.

    x4 = qdd - M^-1 (J_a^T x3 - C(q, v) v - G) and x5 = dx3/dt - (f1 u - f2(q, v)), with the
    true v, qdd, dx3/dt and the nominal M, C, G, J_a, f1, f2. Writes x4 (n,) [rad/s^2] and
    x5 (n_v,) [N/s]; xdot (the state's size) is scratch.
    """
    n, n_v = x4.shape[0], u.shape[0]  # joints, valves
    plant_derivative(plant, plant_work, t, x, u, xdot)
    q = x[:n]
    v = x[n : 2 * n]
    plant_kinematics(model, model_work, q, v)
    act = model.actuators
    rhs = model_work.torque
    for j in range(n):
        rhs[j] = -model_work.bias[j]
    for i in range(n_v):
        p1 = x[2 * n + i]
        p2 = x[2 * n + n_v + i]
        force = act.area_cap[i] * p1 - act.area_rod[i] * p2
        c_dot = 0.0
        for j in range(n):
            rhs[j] += model_work.jacobian[i, j] * force
            c_dot += model_work.jacobian[i, j] * v[j]
        c = model_work.length[i]
        force_rate = act.area_cap[i] * xdot[2 * n + i] - act.area_rod[i] * xdot[2 * n + n_v + i]
        nominal = valve_authority(act, i, c, p1, p2, u[i] >= 0.0) * u[i]
        x5[i] = force_rate - nominal + motion_and_leakage_rate(act, i, c, c_dot, p1, p2)
    solve_spd(model_work.mass, rhs, model_work.cholesky, x4)
    for j in range(n):
        x4[j] = xdot[n + j] - x4[j]
