"""State checks: a non-finite state, a pressure out of its physical range or a stroke end.

A chamber pressure's physical range is [p_v - band, Ps + tol]: the cavitating chambers cannot
fall below the vapour pressure p_v (`hydftc.actuators.cavitation`), band being the floor's
transition width, and none rises far above the supply (`simulation.pressure_tolerance`). The
stroke ends stop the run only with `simulation.on_limit = "stop"` (`stop_at_limit` of the plant).
"""

from __future__ import annotations

import numpy as np

from hydftc.actuators.end_stop import (
    EXTENDED,
    RETRACTED,
    EndStopEvent,
    end_stop_events,
    penetration,
)
from hydftc.actuators.parameters import KIND_ROTARY
from hydftc.compiler.jit import loop, per_sample
from hydftc.plant.dynamics import plant_kinematics
from hydftc.plant.integrator import STEP_FAILED, WORST
from hydftc.plant.kernels import evaluate_kinematics
from hydftc.plant.parameters import (
    PlantParams,
    PlantWorkspace,
    joint_count,
    kinematics_layout,
    make_workspace,
)

STATUS_OK = 0
STATUS_NON_FINITE = 1
STATUS_PRESSURE = 2
STATUS_END_STOP = 3  # index: the actuator
STATUS_STEP_SIZE = 4  # the error-controlled step fell below its minimum; index: worst component

QUANTITIES = ("joint position", "joint velocity", "chamber-1 pressure", "chamber-2 pressure")
UNITS = ("rad", "rad/s", "Pa", "Pa")


@per_sample
def pressure_range(params: PlantParams, i: int) -> tuple[float, float]:
    """The physical range (low, high) [Pa] of valve i's chamber pressures (module docstring).

    With the supply model the supply's bound is the highest pressure it holds, the relief valve
    passing all of the pump's flow, P_crack + Q_p / k_r, if that is above the nominal Ps.
    """
    low = params.vapour_pressure - params.cavitation_band
    if not np.isfinite(low):  # without cavitation (A158): A7's bound
        low = params.actuators.return_pressure[i] - params.pressure_tolerance
    supply = params.supply
    bound = params.actuators.supply_pressure[i]
    if supply.enabled:
        bound = max(bound, supply.relief_pressure + supply.pump_flow / supply.relief_gain)
    return low, bound + params.pressure_tolerance


@per_sample
def check_state(params: PlantParams, work: PlantWorkspace, x: np.ndarray) -> tuple[int, int]:
    """Return (status, index) of the first problem found in x, or (STATUS_OK, -1).

    The index is that of the state entry, or of the cylinder (`Robot.all_actuators`) for
    STATUS_END_STOP (checked only if params.stop_at_limit; it overwrites work's kinematics with
    those at x).
    """
    n, n_v = work.bias.shape[0], params.actuators.area_cap.shape[0]  # joints, valves
    if work.step_state[STEP_FAILED] != 0.0:
        return STATUS_STEP_SIZE, int(work.step_state[WORST])
    for j in range(x.shape[0]):
        if not np.isfinite(x[j]):
            return STATUS_NON_FINITE, j
    for j in range(2 * n, 2 * n + 2 * n_v):
        low, high = pressure_range(params, (j - 2 * n) % n_v)
        if x[j] < low or x[j] > high:
            return STATUS_PRESSURE, j
    if params.supply.enabled:  # the supply pressure, the state's last entry
        low, high = pressure_range(params, 0)
        if x[x.shape[0] - 1] < low or x[x.shape[0] - 1] > high:
            return STATUS_PRESSURE, x.shape[0] - 1
    if params.stop_at_limit:
        plant_kinematics(params, work, x[:n], x[n : 2 * n])
        cyl = params.cylinders
        for k in range(cyl.stroke_min.shape[0]):
            if penetration(work.cylinder_length[k], cyl.stroke_min[k], cyl.stroke_max[k]) > 0.0:
                return STATUS_END_STOP, k
    return STATUS_OK, -1


def describe_failure(
    params: PlantParams, status: int, index: int, t: float, x: np.ndarray,
    actuator_names: tuple[str, ...], joint_names: tuple[str, ...],
    cylinder_names: tuple[str, ...] | None = None,
) -> str:
    """One-line diagnosis of a failed state check.

    actuator_names name the valves (n_v,), cylinder_names the cylinders (n_a,) (None: the
    valves', for a robot with one cylinder per valve).
    """
    n, n_v = len(joint_names), len(actuator_names)
    if status == STATUS_END_STOP:
        names = actuator_names if cylinder_names is None else cylinder_names
        return _describe_end_stop(params, index, t, x, names[index])
    value = x[index]
    if params.supply.enabled and index == x.shape[0] - 1:
        block, i = 4, 0
        what = f"supply pressure = {value:.6g} Pa"
    else:
        block, i = divmod(index, n) if index < 2 * n else (2 + (index - 2 * n) // n_v,
                                                            (index - 2 * n) % n_v)
        owner = f"joint '{joint_names[i]}'" if block < 2 else f"actuator '{actuator_names[i]}'"
        what = f"{QUANTITIES[block]} of {owner} = {value:.6g} {UNITS[block]}"
    if status == STATUS_NON_FINITE:
        return f"simulation diverged at t = {t:.6f} s: {what} is not finite"
    if status == STATUS_STEP_SIZE:
        return (f"simulation stopped at t = {t:.6f} s: the bs3 integrator's step fell below "
                f"its minimum (simulation.rtol / simulation.atol cannot be met); largest error "
                f"in the {what}")
    low, high = pressure_range(params, i)
    return (
        f"simulation stopped at t = {t:.6f} s: {what} is outside its physical range "
        f"[{'p_v - band' if np.isfinite(params.vapour_pressure) else 'Pr - tol'}, "
        f"{'P_relief' if params.supply.enabled else 'Ps'} + tol] = "
        f"[{low:.6g}, {high:.6g}] Pa (p_v: simulation.vapour_pressure, "
        f"band: simulation.cavitation_band, tol: simulation.pressure_tolerance)"
    )


def _describe_end_stop(params: PlantParams, i: int, t: float, x: np.ndarray, name: str) -> str:
    """One-line diagnosis of cylinder i beyond an end of its stroke."""
    n, cyl = joint_count(params), params.cylinders
    offset = kinematics_layout(n, cyl.kind.shape[0], params.actuators.kind.shape[0]).cylinder_length
    c = evaluate_kinematics(params, x[:n], x[n : 2 * n])[offset + i]
    low, high = cyl.stroke_min[i], cyl.stroke_max[i]
    end, limit = (EXTENDED, high) if c > high else (RETRACTED, low)
    unit = "rad" if cyl.kind[i] == KIND_ROTARY else "m"
    return (
        f"simulation stopped at t = {t:.6f} s: actuator '{name}' hit its {end} end stop: "
        f"position {c:.6g} {unit} is {abs(c - limit):.3g} {unit} beyond the stroke end "
        f"{limit:.6g} {unit} (stroke [{low:.6g}, {high:.6g}] {unit}); set "
        f'simulation.on_limit = "continue" to run on the end stop'
    )


@loop
def _actuator_positions(
    params: PlantParams, work: PlantWorkspace, position: np.ndarray, still: np.ndarray,
    out: np.ndarray,
) -> None:
    """Cylinder coordinates c (R, n_a) into out at the joint positions (R, n) [rad]."""
    for r in range(position.shape[0]):
        plant_kinematics(params, work, position[r], still)
        for i in range(out.shape[1]):
            out[r, i] = work.cylinder_length[i]


def recorded_end_stop_events(
    params: PlantParams, names: tuple[str, ...], time: np.ndarray, position: np.ndarray
) -> tuple[EndStopEvent, ...]:
    """The end-stop contacts of a run, from its recorded joint positions.

    Args:
        params: The plant that ran.
        names: Cylinder names (n_a,) (`Robot.all_actuators`).
        time: Record times (R,) [s].
        position: Recorded joint positions (R, n) [rad].
    """
    position = np.ascontiguousarray(position, dtype=float)  # (R, n)
    cyl = params.cylinders
    lengths = np.zeros((position.shape[0], cyl.kind.shape[0]))  # (R, n_a) [m] (rotary: [rad])
    n = position.shape[1]
    _actuator_positions(params, make_workspace(params), position, np.zeros(n), lengths)
    return end_stop_events(names, time, lengths, cyl.stroke_min, cyl.stroke_max)
