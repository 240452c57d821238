"""The sampled-data closed loop: controller every period, plant integrated with the command held.

Per controller sample k at t_k = k T:
1. measure q, P1, P2 (plus optional Gaussian noise, then the sensor faults) — all the controller
   may see (Assumption 2);
2. the controller computes u, saturated to the valve limits (eq. 39); the diagnoser reads
   what the controller saw and the saturated u, and writes its current alarm
   (`hydftc.compiler.diagnosers`; it changes nothing the law or the plant computes);
3. the tracking error is stored, and every `record_every` samples a record row;
4. the plant advances T with u held (zero-order hold): `substeps` RK4 steps of h, or
   error-controlled Bogacki-Shampine steps ending exactly at t + T (`simulation.integrator`);
5. the state is checked: a non-finite value or a pressure far outside [Pr, Ps] stops the run.

Three loops share these pieces: `run_compiled` runs everything inside one numba function, with
any compiled law: it calls the law through the interface of `hydftc.compiler.laws` (`law_step`,
`law_estimates`), which numba resolves from the law's type, and records the estimates the law
declares and nothing else of it. The built-in backstepping law (a `BacksteppingLaw`: its
NamedTuples) and any law kept in one flat memory (a `KernelLaw` of a `ControllerKernel`: called
through its address, on n joints and n_v valves) are two such laws; a law of another structure
is a registration, not a new loop. `hydftc.simulation.stepper.run_python` calls any
`Controller.step` from Python and one compiled call per sample for the rest; `run_oracle` calls
it too, with the plant integrated in Python from the Pinocchio-based `oracle_derivative` (slow;
the oracle for the compiled plant).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.actuators.valve import limited_command
from hydftc.compiler.diagnosers import diagnoser_step, registered_diagnoser
from hydftc.compiler.handles import by_handle
from hydftc.compiler.jit import compiled, loop, per_sample, per_sample_inline
from hydftc.compiler.laws import law_estimates, law_step, registered
from hydftc.compiler.parallel import Call
from hydftc.controllers.base import Controller
from hydftc.diagnosers.alarms import empty_alarm
from hydftc.faults.channels import INTERNAL_LEAKAGE, SUPPLY_DROP
from hydftc.faults.table import apply_sensor_faults, channel_value, record_fault_values
from hydftc.model.robot import Robot
from hydftc.plant.checks import STATUS_OK, check_state
from hydftc.plant.integrator import StepControl, integrate_sample
from hydftc.plant.oracle import oracle_derivative
from hydftc.plant.parameters import Plant, PlantParams, PlantWorkspace
from hydftc.scenario.reference import Reference, reference_position
from hydftc.simulation.trace import Trace
from hydftc.simulation.truth import lumped_disturbances


class LoopSettings(NamedTuple):
    """Timing and measurement settings of a run.

    Attributes:
        period: Controller period T [s].
        plant_step: RK4 step h = T / substeps [s].
        substeps: Plant steps per controller period [-].
        samples: Number of controller samples [-].
        record_every: Controller samples per record row [-].
        position_std: Standard deviation of the position noise [rad].
        pressure_std: Standard deviation of the pressure noise [Pa].
        seed: Seed of the measurement noise [-].
        integration: How the plant is integrated over a sample (method, RK4 step, tolerances).
    """

    period: float
    plant_step: float
    substeps: int
    samples: int
    record_every: int
    position_std: float
    pressure_std: float
    seed: int
    integration: StepControl


class Truth(NamedTuple):
    """What the bookkeeping needs besides the controller: plant, nominal model, reference."""

    plant: PlantParams
    plant_work: PlantWorkspace
    model: PlantParams
    model_work: PlantWorkspace
    reference: Reference


class Buffers(NamedTuple):
    """Per-sample scratch of the loop."""

    measured: np.ndarray  # (n + 3n_v,) y = [q, P1, P2, Ps] as measured; q, p1, p2, ps views
    held: np.ndarray  # (n + 3n_v,) last y before a stuck-at sensor fault (NaN: none yet)
    q: np.ndarray  # (n,) measured positions [rad]
    p1: np.ndarray  # (n_v,) measured P1 [Pa]
    p2: np.ndarray  # (n_v,) measured P2 [Pa]
    u: np.ndarray  # (n_v,) command [V]
    qd: np.ndarray  # (n,) reference positions [rad]
    x4: np.ndarray  # (n,)
    x5: np.ndarray  # (n_v,)
    xdot: np.ndarray  # (m,) m = the plant state's size, 2n + 2n_v (+ 2n_v spool states)
    ps: np.ndarray  # (n_v,) measured supply pressure at each valve's port [Pa] (NaN: no sensor)
    supply_sensed: np.ndarray  # (n_v,) 1 where a supply-pressure sensor measures the port [-]
    alarm: np.ndarray  # (A,) the diagnoser's current alarm (hydftc.diagnosers.alarms)


def make_buffers(n: int, size: int | None = None, valves: int | None = None,
                 supply_sensed: tuple[bool, ...] | None = None) -> Buffers:
    """The loop's scratch arrays for n joints, `valves` valves (None: n), a state of `size`.

    `supply_sensed` (n_v,): which valves' supply ports a sensor measures (None: none).
    """
    n_v = n if valves is None else valves
    measured = np.zeros(n + 3 * n_v)
    measured[n + 2 * n_v :] = np.nan  # Ps: NaN where no sensor measures it
    sensed = np.zeros(n_v) if supply_sensed is None else np.asarray(supply_sensed, dtype=float)
    return Buffers(
        measured, np.full(n + 3 * n_v, np.nan), measured[:n], measured[n : n + n_v],
        measured[n + n_v : n + 2 * n_v], u=np.zeros(n_v), qd=np.zeros(n), x4=np.zeros(n),
        x5=np.zeros(n_v), xdot=np.zeros(2 * n + 2 * n_v if size is None else size),
        ps=measured[n + 2 * n_v :], supply_sensed=sensed, alarm=empty_alarm(),
    )


@per_sample
def measure(truth: Truth, settings: LoopSettings, t: float, x: np.ndarray, buf: Buffers) -> None:
    """Sample q, P1, P2 (and Ps where sensed) from the state at t [s], with noise and faults.

    Ps at a valve's supply port is its nominal supply pressure (with the supply model: the
    supply's pressure state) less the supply drop acting on it (the plant's own,
    `hydftc.plant.dynamics`). Noise if configured (numba's generator; the
    pressure noise on Ps too, drawn after P1, P2, so a robot without a supply sensor draws as
    before), then the sensor faults (`hydftc.faults.table.apply_sensor_faults`).
    """
    n, n_v = buf.q.shape[0], buf.p1.shape[0]  # joints, valves
    for j in range(n):
        buf.q[j] = x[j]
        if settings.position_std > 0.0:
            buf.q[j] += np.random.normal(0.0, settings.position_std)
    for i in range(n_v):
        buf.p1[i] = x[2 * n + i]
        buf.p2[i] = x[2 * n + n_v + i]
        if settings.pressure_std > 0.0:
            buf.p1[i] += np.random.normal(0.0, settings.pressure_std)
            buf.p2[i] += np.random.normal(0.0, settings.pressure_std)
    modelled = truth.plant.supply.enabled  # the supply model's Ps: the state's last entry
    for i in range(n_v):
        if buf.supply_sensed[i] != 0.0:
            port = x[x.shape[0] - 1] if modelled else truth.plant.actuators.supply_pressure[i]
            buf.ps[i] = port - channel_value(truth.plant.disturbances.faults, SUPPLY_DROP, i, t)
            if settings.pressure_std > 0.0:
                buf.ps[i] += np.random.normal(0.0, settings.pressure_std)
    apply_sensor_faults(truth.plant.disturbances.faults, t, buf.held, buf.measured)


@compiled
def seed_noise(seed: int) -> None:
    """Seed numba's generator used by `measure`."""
    np.random.seed(seed)


@per_sample_inline
def saturate(plant: PlantParams, u: np.ndarray) -> None:
    """Clip u to the valve limits in place (eq. 39)."""
    for i in range(u.shape[0]):
        u[i] = limited_command(plant.actuators, i, u[i])


@per_sample
def bookkeeping(
    truth: Truth, settings: LoopSettings, trace: Trace, buf: Buffers, k: int, t: float,
    x: np.ndarray, x4_hat: np.ndarray, x5_hat: np.ndarray, c_hat: np.ndarray, s: np.ndarray,
) -> None:
    """Store the tracking error of sample k and, every record_every samples, a record row."""
    n, n_v = buf.qd.shape[0], buf.u.shape[0]  # joints, valves
    reference_position(truth.reference, t, buf.qd)
    trace.error_time[k] = t
    for j in range(n):
        trace.error[k, j] = x[j] - buf.qd[j]
    if k % settings.record_every != 0:
        return
    r = k // settings.record_every
    lumped_disturbances(
        truth.plant, truth.plant_work, truth.model, truth.model_work, t, x, buf.u, buf.xdot,
        buf.x4, buf.x5,
    )
    trace.time[r] = t
    for j in range(n):
        trace.position[r, j] = x[j]
        trace.desired[r, j] = buf.qd[j]
        trace.velocity[r, j] = x[n + j]
        trace.mismatched_estimate[r, j] = x4_hat[j]
        trace.mismatched_true[r, j] = buf.x4[j]
        trace.measured_position[r, j] = buf.q[j]
    for i in range(n_v):
        trace.pressure_cap[r, i] = x[2 * n + i]
        trace.pressure_rod[r, i] = x[2 * n + n_v + i]
        trace.command[r, i] = buf.u[i]
        trace.matched_estimate[r, i] = x5_hat[i]
        trace.matched_true[r, i] = buf.x5[i]
        trace.leakage_estimate[r, i] = c_hat[i]
        trace.leakage_true[r, i] = channel_value(
            truth.plant.disturbances.faults, INTERNAL_LEAKAGE, i, t
        )
        trace.switch[r, i] = s[i]
        trace.measured_pressure_cap[r, i] = buf.p1[i]
        trace.measured_pressure_rod[r, i] = buf.p2[i]
        trace.measured_supply_pressure[r, i] = buf.ps[i]
    for a in range(buf.alarm.shape[0]):
        trace.alarm[r, a] = buf.alarm[a]
    record_fault_values(truth.plant.disturbances.faults, t, trace.fault_value[r])


@per_sample
def diagnose(truth: Truth, diagnoser: tuple, buf: Buffers, t: float, switch: np.ndarray) -> None:
    """Saturate the law's u (as applied) and run the diagnoser's step on the sample at t [s].

    The diagnoser sees what the law saw (q, P1, P2, the supply sensors), the saturated u and
    the law's detector flags `switch` (n_v,); it writes its current alarm into `buf.alarm`.
    Every loop calls it before `close_sample`, which records and applies u as saturated here.
    """
    saturate(truth.plant, buf.u)
    diagnoser_step(diagnoser, t, buf.q, buf.p1, buf.p2, buf.u, buf.ps, switch, buf.alarm)


@per_sample
def close_sample(
    truth: Truth, settings: LoopSettings, trace: Trace, buf: Buffers, k: int, t: float,
    x: np.ndarray, x4_hat: np.ndarray, x5_hat: np.ndarray, c_hat: np.ndarray, s: np.ndarray,
) -> tuple[int, int]:
    """Steps 3-5 after `diagnose` saturated buf.u: record, advance the plant, check.

    One compiled call per sample, so the Python loop unboxes the truth once, not four times.

    Returns:
        (status, index) of `check_state`.
    """
    bookkeeping(truth, settings, trace, buf, k, t, x, x4_hat, x5_hat, c_hat, s)
    integrate_sample(truth.plant, truth.plant_work, settings.integration, t, x, buf.u)
    return check_state(truth.plant, truth.plant_work, x)


@loop
def run_compiled(
    truth: Truth, settings: LoopSettings, law: tuple, diagnoser: tuple, x: np.ndarray,
    trace: Trace, buf: Buffers,
) -> tuple[int, int, int]:
    """Run the whole closed loop with a compiled law; x is advanced in place.

    Args:
        truth: Plant, nominal model and reference.
        settings: Timing and noise.
        law: A law registered with `hydftc.compiler.laws` (the built-in `BacksteppingLaw`, a
            `KernelLaw`), called through `law_step`; its declared estimates are recorded.
        diagnoser: A diagnoser registered with `hydftc.compiler.diagnosers`, called through
            `diagnoser_step` after the law, with what the law saw and the saturated u; its
            current alarm is recorded. It changes nothing the law or the plant computes.
        x: State, advanced in place.
        trace: Where the run is recorded.
        buf: Per-sample scratch.

    Returns:
        (status, state index, samples done): status STATUS_OK or the failed check's code.
    """
    seed_noise(settings.seed)
    est = law_estimates(law)
    for k in range(settings.samples):
        t = k * settings.period
        measure(truth, settings, t, x, buf)
        law_step(law, t, buf.q, buf.p1, buf.p2, buf.u)
        diagnose(truth, diagnoser, buf, t, est.switch)
        status, index = close_sample(
            truth, settings, trace, buf, k, t, x, est.mismatched, est.matched, est.leakage,
            est.switch,
        )
        if status != STATUS_OK:
            return status, index, k + 1
    return STATUS_OK, -1, settings.samples


def compile_jobs(compiled_loop, arguments: tuple) -> tuple[tuple[Call, ...], ...]:
    """The large parts `run_compiled` calls, as jobs that compile side by side.

    For `hydftc.compiler.parallel.compile_side_by_side`, largest first: the law's step, the
    plant's sample (its two large callees first), the measurement and the diagnoser's step.
    Each call is the loop's own, with arguments of the same types (`arguments`: the loop's,
    NamedTuples not yet by handle); `tests/test_compiler_progress.py` checks on an empty
    cache that the loop then compiles none of them.
    """
    truth, settings, law, diagnoser, x, trace, buf = arguments
    found = registered(law)
    if found is None:
        raise TypeError(f"{type(law).__name__} is not a law registered with hydftc.compiler.laws")
    watcher = registered_diagnoser(diagnoser)
    if watcher is None:
        raise TypeError(f"{type(diagnoser).__name__} is not a diagnoser registered with "
                        "hydftc.compiler.diagnosers")
    # the types the loop's call has; the Python body (plain already under NUMBA_DISABLE_JIT)
    estimates = getattr(found.estimates, "py_func", found.estimates)(law)
    law_job = (Call(found.step, (*law, 0.0, buf.q, buf.p1, buf.p2, buf.u)),)
    sample = (truth, settings, trace, buf, 0, 0.0, x, *estimates)
    plant_job = (
        Call(bookkeeping, sample),
        Call(integrate_sample,
             (truth.plant, truth.plant_work, settings.integration, 0.0, x, buf.u)),
        Call(close_sample, sample),
    )
    measure_job = (
        Call(measure, (truth, settings, 0.0, x, buf)),
        Call(watcher.step, (*diagnoser, 0.0, buf.q, buf.p1, buf.p2, buf.u, buf.ps,
                            estimates[3], buf.alarm)),
    )
    return law_job, plant_job, measure_job


def oracle_rk4_step(
    robot: Robot, params: Plant, work: PlantWorkspace, t: float, x: np.ndarray,
    u: np.ndarray, h: float,
) -> None:
    """`rk4_step` in Python on `oracle_derivative` (same stages and update formula)."""
    k1 = oracle_derivative(robot, params, work, t, x, u)
    k2 = oracle_derivative(robot, params, work, t + 0.5 * h, x + 0.5 * h * k1, u)
    k3 = oracle_derivative(robot, params, work, t + 0.5 * h, x + 0.5 * h * k2, u)
    k4 = oracle_derivative(robot, params, work, t + h, x + h * k3, u)
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def run_oracle(
    truth: Truth, settings: LoopSettings, controller: Controller, diagnoser: tuple,
    robot: Robot, x: np.ndarray, trace: Trace, buf: Buffers,
) -> tuple[int, int, int]:
    """`run_python` with the plant integrated from the Pinocchio oracle derivative.

    The compiled steps get the tuples by handle, as in `run_python` (the same compiled code);
    the oracle plant reads them in Python.
    """
    seed_noise(settings.seed)
    nan = np.full(buf.u.shape[0], np.nan)
    h = settings.plant_step
    truth_r, settings_r, trace_r, buf_r = map(by_handle, (truth, settings, trace, buf))
    plant_r, work_r = by_handle(truth.plant), by_handle(truth.plant_work)
    for k in range(settings.samples):
        t = k * settings.period
        measure(truth_r, settings_r, t, x, buf_r)
        buf.u[:] = controller.step(t, buf.q.copy(), buf.p1.copy(), buf.p2.copy())
        saturate(plant_r, buf.u)
        est = controller.estimates()
        x4_hat, x5_hat, c_hat, s = est if est is not None else (nan, nan, nan, nan)
        diagnoser_step(diagnoser, t, buf.q, buf.p1, buf.p2, buf.u, buf.ps,
                       np.ascontiguousarray(s, dtype=float), buf.alarm)
        bookkeeping(truth_r, settings_r, trace_r, buf_r, k, t, x, x4_hat, x5_hat, c_hat, s)
        for j in range(settings.substeps):
            oracle_rk4_step(robot, truth.plant, truth.plant_work, t + j * h, x, buf.u, h)
        status, index = check_state(plant_r, work_r, x)
        if status != STATUS_OK:
            return status, index, k + 1
    return STATUS_OK, -1, settings.samples
