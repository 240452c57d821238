"""Plant integration over one controller sample with the valve command held (zero-order hold).

Two methods, chosen by `simulation.integrator`:

- ``"rk4"``: classical Runge-Kutta at the fixed step `simulation.plant_step` (h = T / substeps);
- ``"bs3"``: the Bogacki-Shampine 3(2) embedded pair (Bogacki and Shampine 1989; MATLAB's
  ode23, Simulink's ode23) with its step controlled inside each controller sample. The sample
  boundary is always hit exactly (the held command changes there), so a sample starts with a
  fresh first stage; within a sample the last stage of an accepted step is the first of the
  next (first same as last). Why this pair rather than Dormand-Prince 5(4): the table cells need
  only a few significant digits (docs/assumptions.md A21, A52), where a third-order pair with
  4 derivatives per step is cheaper than a fifth-order one with 7, and the plant is only
  piecewise smooth (orifice roots, end stops, sampled command), which takes the advantage of
  high order away.

The error of a step is the difference of the third- and second-order solutions, measured per
state component in the max norm against ``atol * scale + rtol * max(|x|, |x_new|)``, where the
scale is 1 rad (or 1 m) for positions, 1 rad/s (or 1 m/s) for velocities and the actuator's
supply pressure P_s for pressures (A52). The next step is the usual
``h * clip(SAFETY * err^(-1/3), FACTOR_MIN, FACTOR_MAX)`` (Hairer, Norsett and Wanner, Solving
ODEs I, II.4), at most one controller period. A step that would fall below
``MIN_STEP_FRACTION`` of the period (a non-finite or unresolvable derivative) stops the run with
`STEP_FAILED` recorded in the workspace's step state, which `check_state` reports.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample
from hydftc.plant.dynamics import plant_derivative
from hydftc.plant.parameters import PlantParams, PlantWorkspace

RK4 = 0
BS3 = 1
#: Integrator names of `simulation.integrator`, index = method code.
INTEGRATORS = ("rk4", "bs3")

# Bogacki-Shampine 3(2): stage times c, the third-order weights B and the error weights E
# (third- minus second-order solution). Stages 2 and 3 use only the previous slope:
# a21 = c2 = 1/2, a32 = c3 = 3/4.
BS3_C2 = 0.5
BS3_C3 = 0.75
BS3_B = (2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0)
BS3_E = (-5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0)
#: Step-size controller (Hairer, Norsett and Wanner, I, II.4, eq. 4.13): safety factor and the
#: limits of the change of h per step [-].
SAFETY = 0.9
FACTOR_MIN = 0.2
FACTOR_MAX = 5.0
#: Exponent of the error in the step update: -1 / (lower order + 1) [-].
ERROR_EXPONENT = -1.0 / 3.0
#: Smallest step allowed, as a fraction of the controller period [-] (about 2e-14 s at 0.2 ms:
#: a step this small resolves nothing a double can hold about the state).
MIN_STEP_FRACTION = 1e-10
#: Layout of `PlantWorkspace.step_state` (5,).
NEXT_STEP, ACCEPTED, REJECTED, STEP_FAILED, WORST = range(5)


class StepControl(NamedTuple):
    """How the plant is integrated over one controller sample.

    Attributes:
        method: RK4 or BS3 (index into `INTEGRATORS`).
        period: Controller period T [s]: every sample ends exactly at t + T.
        step: RK4 step h = T / substeps [s] (not used by BS3).
        substeps: RK4 steps per sample [-].
        rtol: Relative tolerance of BS3 [-].
        atol: Absolute tolerance of BS3, in units of each component's scale (1 rad, 1 rad/s,
            P_s) [-].
    """

    method: int
    period: float
    step: float
    substeps: int
    rtol: float
    atol: float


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


@per_sample
def integrate_sample(
    params: PlantParams, work: PlantWorkspace, control: StepControl, t: float, x: np.ndarray,
    u: np.ndarray,
) -> None:
    """Advance x in place from t to t + T [s] with u [V] held, by the configured method."""
    if control.method == BS3:
        bs3_sample(params, work, control, t, x, u)
    else:
        advance(params, work, t, x, u, control.step, control.substeps)


@per_sample
def _bs3_stage(work: PlantWorkspace, s: int, x: np.ndarray, h: float) -> float:
    """Write stage s's state into work.stage (s = 3: the third-order solution); its time offset."""
    k, stage = work.slopes, work.stage
    if s == 3:
        for j in range(x.shape[0]):
            stage[j] = x[j] + h * (BS3_B[0] * k[0, j] + BS3_B[1] * k[1, j] + BS3_B[2] * k[2, j])
        return h
    offset = BS3_C2 * h if s == 1 else BS3_C3 * h
    for j in range(x.shape[0]):
        stage[j] = x[j] + offset * k[s - 1, j]
    return offset


@per_sample
def _bs3_error(work: PlantWorkspace, control: StepControl, x: np.ndarray, h: float) -> float:
    """Scaled max-norm error of the step x -> work.stage [-]; inf if not finite.

    Stores the index of the component with the largest scaled error in the step state.
    """
    k, y, scale = work.slopes, work.stage, work.error_scale
    worst, where = 0.0, 0
    for j in range(x.shape[0]):
        error = h * (BS3_E[0] * k[0, j] + BS3_E[1] * k[1, j] + BS3_E[2] * k[2, j]
                     + BS3_E[3] * k[3, j])
        ratio = abs(error) / (control.atol * scale[j] + control.rtol * max(abs(x[j]), abs(y[j])))
        if not np.isfinite(ratio):
            ratio = np.inf
        if ratio > worst:
            worst, where = ratio, j
    work.step_state[WORST] = where
    return worst


@per_sample
def _bs3_step_size(free: float, remaining: float) -> tuple[float, bool]:
    """The step [s] to try from the free step and the time left in the sample; whether it ends it.

    A step that would leave less than itself is stretched to the end, or halved so that the
    last two are equal (no sliver of a step before the boundary).
    """
    if free >= remaining:
        return remaining, True
    if 2.0 * free > remaining:
        return 0.5 * remaining, False
    return free, False


def make_bs3_sample(derivative):
    """The BS3 sample integrator of a `per_sample` ``derivative(params, work, t, x, u, out)``.

    The plant's is `bs3_sample` (of `plant_derivative`); a test's may integrate a linear ODE.

    ``work`` needs the fields slopes (4, m), stage (m,), step_state (5,) and error_scale (m,)
    of `PlantWorkspace`; ``params`` is only passed on to the derivative.
    """

    @per_sample
    def bs3_sample(params, work, control: StepControl, t: float, x: np.ndarray,
                   u: np.ndarray) -> None:
        """Advance x in place from t to t + T [s] by error-controlled BS3 steps, u [V] held.

        The free step at the end of a sample is kept in work.step_state for the next; accepted
        and rejected steps are counted there. One derivative call site (a loop over the
        stages), as in `rk4_step`. Stage s's slope goes to work.slopes[s], its state to
        work.stage.
        """
        k, y, state = work.slopes, work.stage, work.step_state
        m = x.shape[0]
        free = state[NEXT_STEP] if state[NEXT_STEP] > 0.0 else control.period  # unclipped step
        s, h, last, stage_time = 0, 0.0, False, t
        done = 0.0  # time integrated in this sample [s]: the first step sees exactly T left
        for j in range(m):
            y[j] = x[j]
        while True:
            derivative(params, work, stage_time, y, u, k[s])
            if s == 3:
                err = _bs3_error(work, control, x, h)
                factor = FACTOR_MAX if err == 0.0 else SAFETY * err ** ERROR_EXPONENT
                if err <= 1.0:
                    state[ACCEPTED] += 1.0
                    for j in range(m):
                        x[j] = y[j]
                        k[0, j] = k[3, j]  # first same as last
                    proposal = h * min(factor, FACTOR_MAX)
                    free = min(max(free, proposal) if last else proposal, control.period)
                    if last:
                        state[NEXT_STEP] = free
                        return
                    done += h
                else:
                    state[REJECTED] += 1.0
                    free = h * max(factor, FACTOR_MIN)
                s = 0
            if s == 0:  # a new step from (t + done, x), its first slope in k[0]
                h, last = _bs3_step_size(free, control.period - done)
                if h < MIN_STEP_FRACTION * control.period:
                    state[STEP_FAILED] = 1.0
                    return
            s += 1
            stage_time = t + (done + _bs3_stage(work, s, x, h))
            if s == 3 and last:
                stage_time = t + control.period  # the sample boundary, as RK4's last stage

    return bs3_sample


#: The plant's BS3 sample integrator.
bs3_sample = make_bs3_sample(plant_derivative)
