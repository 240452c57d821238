"""The compiled half of a loop driven from Python: one compiled call per controller sample.

`run_python` (any `Controller.step` in Python) and the Gymnasium environment (`hydftc.envs`)
drive the same sampled-data loop as `run_compiled`, with the law outside it. Everything else
of a sample runs in one compiled call, `advance`: saturate and record the command, integrate
the plant over the sample, check the state, then measure the next sample and copy the
measurements where the law reads them. `LoopState` holds every array and tuple that call reads
and is passed by handle (`hydftc.compiler.handles`): one pointer, so numba's dispatcher types
one argument instead of eleven, and nothing is allocated per sample.

What the law sees (`LoopState.seen`, views `seen_q`, `seen_p1`, `seen_p2` in Python) is a copy
of the measurements made in compiled code: a law may write into it without changing the record,
and it is overwritten at the next sample (docs/assumptions.md A190).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.handles import by_handle
from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.controllers.base import Controller, Estimates
from hydftc.plant.checks import STATUS_OK
from hydftc.simulation.closed_loop import (
    Buffers,
    LoopSettings,
    Truth,
    close_sample,
    diagnose,
    measure,
    seed_noise,
)
from hydftc.simulation.trace import Trace


class LoopState(NamedTuple):
    """Everything `advance` reads and writes, handed to it as one handle.

    Attributes:
        truth: Plant, nominal model and reference.
        settings: Timing and noise.
        diagnoser: The run's diagnoser (`hydftc.compiler.diagnosers`), stepped after the law.
        trace: Where the run is recorded.
        buf: The loop's per-sample scratch; `buf.u` is the command the law wrote [V].
        x: The plant state, advanced in place (m,).
        estimates: What the law believes, recorded beside the truth (NaN: no estimate); the
            Python side copies the law's estimates into these arrays.
        seen: The measurements as the law receives them (n + 2 n_v,) = [q, P1, P2].
    """

    truth: Truth
    settings: LoopSettings
    diagnoser: tuple
    trace: Trace
    buf: Buffers
    x: np.ndarray
    estimates: Estimates
    seen: np.ndarray


def loop_state(
    truth: Truth, settings: LoopSettings, diagnoser: tuple, trace: Trace, buf: Buffers,
    x: np.ndarray,
) -> LoopState:
    """A `LoopState` over the loop's arrays, with NaN estimates and its own `seen` copy."""
    n, n_v = buf.q.shape[0], buf.u.shape[0]  # joints, valves
    estimates = Estimates(np.full(n, np.nan), *(np.full(n_v, np.nan) for _ in range(3)))
    return LoopState(truth, settings, diagnoser, trace, buf, x, estimates,
                     buf.measured[: n + 2 * n_v].copy())


@per_sample_inline
def show_measurements(state: LoopState) -> None:
    """Copy the measurements of the sample into `state.seen`, where the law reads them."""
    for i in range(state.seen.shape[0]):
        state.seen[i] = state.buf.measured[i]


@per_sample
def first_sample(state: LoopState) -> None:
    """Measure sample 0 (t = 0) and copy it into `state.seen`."""
    measure(state.truth, state.settings, 0.0, state.x, state.buf)
    show_measurements(state)


@per_sample
def advance(state: LoopState, k: int, count: int) -> tuple[int, int, int]:
    """Close samples k .. k + count - 1 with the command `state.buf.u` held, measure the next.

    Each sample is `diagnose` (saturate, the diagnoser's step) and `close_sample` at t = j T
    (record, integrate, check); after it,
    unless it was the run's last, the next sample is measured into `state.seen`, exactly as
    `run_compiled` orders them.

    Returns:
        (status, state index, samples done so far): status STATUS_OK or the failed check's code.
    """
    settings, est = state.settings, state.estimates
    for j in range(k, k + count):
        diagnose(state.truth, state.diagnoser, state.buf, j * settings.period, est.switch)
        status, index = close_sample(
            state.truth, settings, state.trace, state.buf, j, j * settings.period, state.x,
            est.mismatched, est.matched, est.leakage, est.switch,
        )
        if status != STATUS_OK:
            return status, index, j + 1
        if j + 1 < settings.samples:
            measure(state.truth, settings, (j + 1) * settings.period, state.x, state.buf)
            show_measurements(state)
    return STATUS_OK, -1, k + count


def has_estimates(controller: Controller) -> bool:
    """Whether `controller` overrides `Controller.estimates` (else it has none to fetch)."""
    return type(controller).estimates is not Controller.estimates


def copy_estimates(controller: Controller, into: Estimates) -> None:
    """The controller's current estimates into the loop's arrays (NaN where it returns None)."""
    found = controller.estimates()
    for target, value in zip(into, found if found is not None else (np.nan,) * 4, strict=True):
        target[:] = value


def run_python(
    truth: Truth, settings: LoopSettings, controller: Controller, diagnoser: tuple,
    x: np.ndarray, trace: Trace, buf: Buffers,
) -> tuple[int, int, int]:
    """Run the closed loop calling `controller.step` from Python (any controller).

    Per sample: `controller.step` on views of `LoopState.seen` (valid for the call: copy what
    the law keeps), its estimates copied only if the controller has any (`has_estimates`),
    then one compiled `advance`. The same compiled steps as `run_compiled`, in its order.

    Returns:
        (status, state index, samples done): status STATUS_OK or the failed check's code.
    """
    seed_noise(settings.seed)
    state = loop_state(truth, settings, diagnoser, trace, buf, x)
    handle = by_handle(state)
    n, n_v = buf.q.shape[0], buf.u.shape[0]  # joints, valves
    q, p1, p2 = state.seen[:n], state.seen[n : n + n_v], state.seen[n + n_v : n + 2 * n_v]
    step, u, period = controller.step, buf.u, settings.period
    estimates = state.estimates if has_estimates(controller) else None
    if settings.samples > 0:
        first_sample(handle)
    for k in range(settings.samples):
        u[:] = step(k * period, q, p1, p2)
        if estimates is not None:
            copy_estimates(controller, estimates)
        status, index, done = advance(handle, k, 1)
        if status != STATUS_OK:
            return status, index, done
    return STATUS_OK, -1, settings.samples
