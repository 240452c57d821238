"""Fixed-step classical Runge-Kutta (RK4) integration of the plant with held valve command."""

from __future__ import annotations

import numpy as np

from hydftc.compiler.jit import per_sample
from hydftc.plant.dynamics import plant_derivative
from hydftc.plant.parameters import PlantParams, PlantWorkspace


@per_sample
def rk4_step(
    params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray, h: float
) -> None:
    """Advance x in place by one RK4 step of h [s] with u [V] held (zero-order hold).

    The four stages run in one loop, so the derivative is compiled (inlined) once, not four times.
    """
    k, stage = work.slopes, work.stage
    m = x.shape[0]
    for j in range(m):
        stage[j] = x[j]
    for s in range(4):
        offset = 0.0  # stage time and state offset: 0, h/2, h/2, h
        if s > 0:
            offset = h if s == 3 else 0.5 * h
            for j in range(m):
                stage[j] = x[j] + offset * k[s - 1, j]
        plant_derivative(params, work, t + offset, stage, u, k[s])  # t + 0.0 is t
    for j in range(m):
        x[j] += h / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])


@per_sample
def advance(
    params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray, h: float,
    steps: int,
) -> None:
    """Advance x in place by `steps` RK4 steps of h [s] starting at t [s], u held."""
    for k in range(steps):
        rk4_step(params, work, t + k * h, x, u, h)
