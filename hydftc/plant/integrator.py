"""Fixed-step classical Runge-Kutta (RK4) integration of the plant with held valve command."""

from __future__ import annotations

import numpy as np

from hydftc.jit import per_sample
from hydftc.plant.dynamics import plant_derivative
from hydftc.plant.parameters import PlantParams, PlantWorkspace


@per_sample
def rk4_step(
    params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray, h: float
) -> None:
    """Advance x in place by one RK4 step of h [s] with u [V] held (zero-order hold)."""
    k1, k2, k3, k4, stage = work.k1, work.k2, work.k3, work.k4, work.stage
    m = x.shape[0]
    plant_derivative(params, work, t, x, u, k1)
    for j in range(m):
        stage[j] = x[j] + 0.5 * h * k1[j]
    plant_derivative(params, work, t + 0.5 * h, stage, u, k2)
    for j in range(m):
        stage[j] = x[j] + 0.5 * h * k2[j]
    plant_derivative(params, work, t + 0.5 * h, stage, u, k3)
    for j in range(m):
        stage[j] = x[j] + h * k3[j]
    plant_derivative(params, work, t + h, stage, u, k4)
    for j in range(m):
        x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@per_sample
def advance(
    params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray, h: float,
    steps: int,
) -> None:
    """Advance x in place by `steps` RK4 steps of h [s] starting at t [s], u held."""
    for k in range(steps):
        rk4_step(params, work, t + k * h, x, u, h)
