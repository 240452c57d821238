"""Divergence checks: a non-finite state or a pressure far outside [Pr, Ps] stops the run."""

from __future__ import annotations

import numpy as np

from hydftc.jit import per_sample
from hydftc.plant.parameters import PlantParams

STATUS_OK = 0
STATUS_NON_FINITE = 1
STATUS_PRESSURE = 2

QUANTITIES = ("joint position", "joint velocity", "chamber-1 pressure", "chamber-2 pressure")
UNITS = ("rad", "rad/s", "Pa", "Pa")


@per_sample
def check_state(params: PlantParams, x: np.ndarray) -> tuple[int, int]:
    """Return (status, state index) of the first problem found in x, or (STATUS_OK, -1)."""
    n = params.actuators.area_cap.shape[0]
    for j in range(x.shape[0]):
        if not np.isfinite(x[j]):
            return STATUS_NON_FINITE, j
    act = params.actuators
    for j in range(2 * n, 4 * n):
        i = j % n
        low = act.return_pressure[i] - params.pressure_tolerance
        high = act.supply_pressure[i] + params.pressure_tolerance
        if x[j] < low or x[j] > high:
            return STATUS_PRESSURE, j
    return STATUS_OK, -1


def describe_failure(
    params: PlantParams, status: int, index: int, t: float, x: np.ndarray,
    actuator_names: tuple[str, ...], joint_names: tuple[str, ...],
) -> str:
    """One-line diagnosis of a failed state check."""
    n = len(joint_names)
    block, i = divmod(index, n)
    owner = f"joint '{joint_names[i]}'" if block < 2 else f"actuator '{actuator_names[i]}'"
    value = x[index]
    what = f"{QUANTITIES[block]} of {owner} = {value:.6g} {UNITS[block]}"
    if status == STATUS_NON_FINITE:
        return f"simulation diverged at t = {t:.6f} s: {what} is not finite"
    low = params.actuators.return_pressure[i] - params.pressure_tolerance
    high = params.actuators.supply_pressure[i] + params.pressure_tolerance
    return (
        f"simulation diverged at t = {t:.6f} s: {what} is outside the allowed "
        f"[Pr - tol, Ps + tol] = [{low:.6g}, {high:.6g}] Pa"
    )
