"""Fixed-step classical Runge-Kutta (RK4) integration of the plant with held valve command."""

from __future__ import annotations

import numba as nb
import numpy as np

from hydftc.plant.dynamics import plant_derivative
from hydftc.plant.parameters import PlantParams, PlantWorkspace

# Compiled without numba's reference counting (`_nrt=False`), like `plant_derivative`: these
# kernels allocate nothing, and the per-array reference-count pairs numba emits for every
# NamedTuple field and view were ~80% of the derivative's time (4.0 -> 0.7 us at n = 2).
# Anything that would allocate fails to compile ("NRT required but not enabled") instead.
_njit_no_refcount = nb.njit(cache=True, _nrt=False)


@_njit_no_refcount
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


@_njit_no_refcount
def advance(
    params: PlantParams, work: PlantWorkspace, t: float, x: np.ndarray, u: np.ndarray, h: float,
    steps: int,
) -> None:
    """Advance x in place by `steps` RK4 steps of h [s] starting at t [s], u held."""
    for k in range(steps):
        rk4_step(params, work, t + k * h, x, u, h)
