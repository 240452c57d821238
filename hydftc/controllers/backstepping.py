"""The backstepping fault-tolerant law of Section III, eqs. (26)-(32), as a compiled kernel.

The three controllers of the paper are one law with three ways of setting the switching term s
of eq. (26):

- ``SWITCH_NEVER`` (BC2): s = 0, the matched observer's estimate x5_hat is always compensated and
  the leakage identifier is off;
- ``SWITCH_ALWAYS`` (BCA): s = 1, the matched observer is unused and the identifier always adapts;
- ``SWITCH_ON_DETECTION`` (proposed): s_i latches to 1 when |x5_hat_i| >= rho_i (after the
  start-up window); from then on actuator i's identifier adapts and its term replaces x5_hat_i.
- ``SWITCH_COMPOSITE`` (composite, beyond the paper): s_i is set as in ``SWITCH_ON_DETECTION``,
  but the matched observer (21) keeps running in the loop on the residual that the identified
  leakage leaves: its model becomes dx3/dt = f1 u - f2 - s f3 C_t_hat + r, and the law cancels
  r_hat - s f3 C_t_hat. At detection C_t_hat is still 0 (the identifier was off), so the applied
  compensation is continuous: no reconfiguration jump (docs/reconfiguration.md).

Per sample t_k the kernel sees only what Assumption 2 allows (q, P1, P2), then:
1. reads the estimates for t_k: x2_bar, z = x3_bar (Levant differentiators), x4_hat (19),
   x5_hat (21), C_t_hat (24) and d(alpha2)/dt (Levant differentiator on alpha2);
2. evaluates the nominal model at (q, x2_bar): M, C x2_bar + G, c, J_a, f2, f3;
3. updates the detector (26) with x5_hat and sets s;
4. computes alpha2 (30) and u (32), saturated (39); with ``controller.valve_model = "lag"``
   that u is the desired spool position x_s* and the command is the lead that makes the
   controller's spool model reach it (`hydftc.controllers.spool`);
5. advances every estimator to t_k+1 with this sample's data and the held u (their exact
   zero-order-hold discretizations then see exactly the input the plant receives; with "lag",
   the spool estimate that the held u reaches, in place of u).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.actuators.force_dynamics import (
    leakage_regressor,
    motion_and_leakage_rate,
    valve_authority,
)
from hydftc.actuators.valve import limited_command
from hydftc.compiler.jit import allocating, per_sample, per_sample_inline
from hydftc.compiler.laws import register_law
from hydftc.controllers.allocation import allocate_forces
from hydftc.controllers.base import Estimates
from hydftc.controllers.spool import SpoolModel, spool_advance, spool_command, spool_seen
from hydftc.estimators import (
    DetectorParams,
    DetectorState,
    EsoParams,
    IdentifierParams,
    LevantParams,
    detector_step,
    eso_step,
    identifier_step,
    levant_step,
)
from hydftc.plant.dynamics import plant_kinematics
from hydftc.plant.linalg import solve_spd
from hydftc.plant.parameters import PlantParams, PlantWorkspace
from hydftc.scenario.reference import Reference, reference_at

SWITCH_NEVER = 0
SWITCH_ALWAYS = 1
SWITCH_ON_DETECTION = 2
SWITCH_COMPOSITE = 3


class BacksteppingParams(NamedTuple):
    """Everything the law needs, fixed for a run.

    Attributes:
        model: The controller's nominal plant (its disturbances are unused).
        reference: Desired joint trajectory x_d.
        k1: Position gain (n,) [1/s].
        k2: Velocity gain (n,) [1/s].
        k3: Force gain (n_v,) [1/s], per valve.
        switch: SWITCH_NEVER, SWITCH_ALWAYS, SWITCH_ON_DETECTION or SWITCH_COMPOSITE.
        period: Controller sample period T [s].
        min_authority: Floor on f1 that keeps u = (...)/f1 finite [N/(s V)].
        rate_differentiator: Levant differentiator q -> x2_bar.
        force_differentiator: Levant differentiator x3 -> x3_bar.
        alpha2_differentiator: Levant differentiator alpha2 -> d(alpha2)/dt.
        mismatched: Observer (19), states (x1, x2, x4).
        matched: Observer (21), states (x3, x5).
        identifier: Leakage identification (24).
        detector: Fault detection (26).
        spool: The controller's spool model (`hydftc.controllers.spool`; time constants 0:
            the paper's static valve).
        blend: Per-sample weight of a first-order transfer of s, 1 - exp(-T / tau_s) [-];
            0 (all built-in controllers): s jumps to the detector's flag, as in the paper.
        warm_start: Whether C_t_hat starts, at detection, from -x5_hat / f3 (what the matched
            observer has learnt) instead of 0; False for all built-in controllers.

    ``blend`` and ``warm_start`` are the reconfiguration candidates that docs/reconfiguration.md
    evaluates beside ``SWITCH_COMPOSITE`` (experiments/reconfiguration_candidates.py).
    """

    model: PlantParams
    reference: Reference
    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    switch: int
    period: float
    min_authority: float
    rate_differentiator: LevantParams
    force_differentiator: LevantParams
    alpha2_differentiator: LevantParams
    mismatched: EsoParams
    matched: EsoParams
    identifier: IdentifierParams
    detector: DetectorParams
    spool: SpoolModel
    blend: float = 0.0
    warm_start: bool = False


class BacksteppingState(NamedTuple):
    """Internal state of the law, updated in place every sample.

    Attributes:
        rate: Levant state of q (order+1, n).
        force_rate: Levant state of x3 (order+1, n_v).
        alpha2_rate: Levant state of alpha2 (order+1, n_v).
        mismatched: Observer (19) state (n, 3): x1_hat, x2_hat, x4_hat [rad, rad/s, rad/s^2].
        matched: Observer (21) state (n_v, 2): x3_hat, x5_hat [N, N/s] (SWITCH_COMPOSITE: once
            s_i = 1, x5_hat_i is the residual r_hat_i = x5_i + f3_i C_t_hat_i [N/s]).
        leakage: Identified C_t (n_v,) [m^3/(s sqrt(Pa))].
        detector: Detection flags and times, per valve.
        switch: The switching term s actually applied (n_v,) [0/1].
        spool: The controller's spool estimate x_s_hat (n_v,) [V] (unused with the static
            valve).
        started: 0 before the first sample (differentiators initialised on it), else 1.

    n joints, n_v valves (n_v > n with a valve for each of several cylinders on one joint):
    the first two steps are per joint, the force step, its observers, the detector and the
    identifier per valve.
    """

    rate: np.ndarray
    force_rate: np.ndarray
    alpha2_rate: np.ndarray
    mismatched: np.ndarray
    matched: np.ndarray
    leakage: np.ndarray
    detector: DetectorState
    switch: np.ndarray
    spool: np.ndarray
    started: np.ndarray


class BacksteppingWork(NamedTuple):
    """Scratch arrays of the law (n joints, n_v valves)."""

    plant: PlantWorkspace
    force: np.ndarray  # (n_v,) x3 [N]
    p1: np.ndarray  # (n_v,) measured P1 [Pa]
    p2: np.ndarray  # (n_v,) measured P2 [Pa]
    motion: np.ndarray  # (n_v,) f2 [N/s]
    regressor: np.ndarray  # (n_v,) f3
    nominal_rate: np.ndarray  # (n_v,) f1 u - f2 [N/s] (f1 x_s - f2 with the spool lag)
    matched_input: np.ndarray  # (n_v,) the matched observer's known rate [N/s]
    acceleration: np.ndarray  # (n,) nominal acceleration / scratch [rad/s^2]
    qd: np.ndarray  # (n,)
    qd_dot: np.ndarray  # (n,)
    qd_ddot: np.ndarray  # (n,)
    alpha2: np.ndarray  # (n_v,)
    z2: np.ndarray  # (n,)
    vector: np.ndarray  # (n,)
    matrix: np.ndarray  # (n, n)


class BacksteppingLaw(NamedTuple):
    """The built-in law as the compiled loop calls it (`Controller.compiled()` returns it).

    A registered law (`hydftc.compiler.laws`): its step is `backstepping_step` (on its three
    fields), the estimates it declares `backstepping_estimates` of its state.

    Attributes:
        params: Fixed for a run; its ``switch`` is the variant's (`hydftc.controllers.builtin`).
        state: Updated in place every sample.
        work: Scratch.
    """

    params: BacksteppingParams
    state: BacksteppingState
    work: BacksteppingWork


@per_sample_inline
def backstepping_estimates(law: BacksteppingLaw) -> Estimates:
    """The estimates the law declares, as views of its state, in compiled code.

    x4_hat (n,), x5_hat (composite: r_hat once s = 1), C_t_hat and s (n_v,). Taken in compiled
    code (not as views made by Python) so that their types do not depend on the robot: numpy
    calls a strided view of one element contiguous, which would compile the loop again for a
    robot with one joint.
    """
    state = law.state
    return Estimates(state.mismatched[:, 2], state.matched[:, 1], state.leakage, state.switch)


@per_sample
def force_terms(
    params: BacksteppingParams, work: BacksteppingWork, p1: np.ndarray, p2: np.ndarray,
    rate: np.ndarray,
) -> None:
    """x3, f2 and f3 of eq. (11) at the current kinematics; keeps P1, P2 for later terms."""
    act = params.model.actuators
    pw = work.plant
    for i in range(p1.shape[0]):  # valves
        c_dot = 0.0
        for j in range(rate.shape[0]):  # joints
            c_dot += pw.jacobian[i, j] * rate[j]
        c = pw.length[i]
        work.p1[i] = p1[i]
        work.p2[i] = p2[i]
        work.force[i] = act.area_cap[i] * p1[i] - act.area_rod[i] * p2[i]
        work.motion[i] = motion_and_leakage_rate(act, i, c, c_dot, p1[i], p2[i])
        work.regressor[i] = leakage_regressor(act, i, c, p1[i], p2[i])


@per_sample_inline
def nominal_acceleration(work: BacksteppingWork, out: np.ndarray) -> None:
    """M^-1 (J_a^T x3 - C x2_bar - G) of eq. (19) [rad/s^2]."""
    pw = work.plant
    for j in range(out.shape[0]):  # joints
        total = -pw.bias[j]
        for i in range(work.force.shape[0]):  # valves
            total += pw.jacobian[i, j] * work.force[i]
        work.vector[j] = total
    solve_spd(pw.mass, work.vector, pw.cholesky, out)


@per_sample
def warm_start(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork, i: int
) -> None:
    """At detection: C_t_hat_i = -x5_hat_i / f3_i, projected; keeps r_hat - f3 C_t_hat."""
    f3 = work.regressor[i]
    if f3 == 0.0:
        return
    c = min(max(-state.matched[i, 1] / f3, params.identifier.c_min[i]),
            params.identifier.c_max[i])
    state.leakage[i] = c
    if params.switch == SWITCH_COMPOSITE:
        state.matched[i, 1] += f3 * c


@per_sample
def detect(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork, t: float
) -> None:
    """The switching term s of eq. (26) for the sample at t [s]."""
    if params.switch == SWITCH_ON_DETECTION or params.switch == SWITCH_COMPOSITE:
        detector_step(params.detector, state.detector, state.matched[:, 1], t)
        for i in range(state.switch.shape[0]):
            flag = state.detector.flags[i]
            if params.warm_start and flag != 0.0 and state.switch[i] == 0.0:
                warm_start(params, state, work, i)
            if params.blend > 0.0:
                state.switch[i] += params.blend * (flag - state.switch[i])
            else:
                state.switch[i] = flag
    elif params.switch == SWITCH_ALWAYS:
        state.switch[:] = 1.0
    else:
        state.switch[:] = 0.0


@per_sample
def advance_estimators(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork,
    q: np.ndarray, u: np.ndarray,
) -> None:
    """Advance differentiators, observers (19), (21) and identifier (24) to the next sample.

    Uses this sample's measurements and the command u that is held until the next sample, so
    the exact zero-order-hold discretizations see exactly the input the plant receives. The
    matched observer's known rate is f1 x - f2, minus s f3 C_t_hat (this sample's estimate, the
    one the law used) for SWITCH_COMPOSITE, where x is u (static valve) or the spool
    estimate advanced to the next sample by the held u (spool lag: x_s* unless saturated).
    """
    period = params.period
    composite = params.switch == SWITCH_COMPOSITE
    for i in range(u.shape[0]):
        state.spool[i] = spool_advance(params.spool, i, u[i], state.spool[i])
        x = spool_seen(params.spool, i, u[i], state.spool[i])  # [V] what the orifices see
        work.nominal_rate[i] = (
            valve_authority(
                params.model.actuators, i, work.plant.length[i], work.p1[i], work.p2[i],
                x >= 0.0,
            ) * x - work.motion[i]
        )
        work.matched_input[i] = work.nominal_rate[i]
        if composite:
            work.matched_input[i] -= state.switch[i] * work.regressor[i] * state.leakage[i]
    if params.switch != SWITCH_NEVER:
        identifier_step(
            params.identifier, state.leakage, work.regressor, state.force_rate[1],
            work.nominal_rate, state.switch,
        )
    nominal_acceleration(work, work.acceleration)
    eso_step(params.mismatched, state.mismatched, work.acceleration, q)
    eso_step(params.matched, state.matched, work.matched_input, work.force)
    levant_step(params.rate_differentiator, state.rate, q, period)
    levant_step(params.force_differentiator, state.force_rate, work.force, period)
    levant_step(params.alpha2_differentiator, state.alpha2_rate, work.alpha2, period)


@per_sample
def virtual_force(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork, t: float,
    q: np.ndarray,
) -> None:
    """alpha2 of eq. (30) into work.alpha2 [N] and z2 into work.z2 [rad/s].

    The torque M a + C x2 + G of eq. (30) is allocated to the valves by `allocate_forces`
    (J_v^-T where n_v = n); its scratch is work.matrix, the plant workspace's Cholesky factor
    (refactored by every solve_spd on M) and work.acceleration (read before, rewritten after).
    """
    pw = work.plant
    rate = state.rate[1]
    reference_at(params.reference, t, work.qd, work.qd_dot, work.qd_ddot)
    n = q.shape[0]
    for j in range(n):
        z1 = q[j] - work.qd[j]
        alpha1 = work.qd_dot[j] - params.k1[j] * z1
        work.z2[j] = rate[j] - alpha1
        alpha1_dot = work.qd_ddot[j] - params.k1[j] * (rate[j] - work.qd_dot[j])
        work.acceleration[j] = (
            alpha1_dot - z1 - params.k2[j] * work.z2[j] - state.mismatched[j, 2]
        )
    for j in range(n):
        total = pw.bias[j]
        for k in range(n):
            total += pw.mass[j, k] * work.acceleration[k]
        work.vector[j] = total
    allocate_forces(params.model.actuators, pw.jacobian, work.vector, work.matrix, pw.cholesky,
                    work.acceleration, work.alpha2)


@per_sample
def control_law(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork,
    u: np.ndarray,
) -> None:
    """Eq. (32) with the saturation (39): valve voltages u (n_v,) [V].

    SWITCH_COMPOSITE keeps the observer's estimate (then the residual r_hat) at full weight
    beside the identified leakage; the paper's three weight it by 1 - s. With the spool lag,
    eq. (32) gives the desired spool position x_s* and u is the lead
    towards it, saturated again (`spool_command`); with the static valve u = x_s*.
    """
    pw = work.plant
    act = params.model.actuators
    composite = params.switch == SWITCH_COMPOSITE
    alpha2_dot = state.alpha2_rate[1]
    solve_spd(pw.mass, work.z2, pw.cholesky, work.vector)  # M^-1 z2 (M symmetric)
    for i in range(u.shape[0]):  # valves
        coupling = 0.0
        for j in range(work.vector.shape[0]):  # joints
            coupling += pw.jacobian[i, j] * work.vector[j]
        s = state.switch[i]
        kept = 1.0 if composite else 1.0 - s  # weight of x5_hat (or r_hat)
        z3 = work.force[i] - work.alpha2[i]
        numerator = (
            work.motion[i]
            - kept * state.matched[i, 1]
            + s * work.regressor[i] * state.leakage[i]
            + alpha2_dot[i]
            - coupling
            - params.k3[i] * z3
        )
        authority = valve_authority(
            act, i, pw.length[i], work.p1[i], work.p2[i], numerator >= 0.0
        )
        value = numerator / max(authority, params.min_authority)
        target = limited_command(act, i, value)  # x_s* [V]
        command = spool_command(params.spool, i, target, state.spool[i])
        u[i] = limited_command(act, i, command)


@allocating  # once per run: may allocate
def initialise(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork,
    q: np.ndarray, p1: np.ndarray, p2: np.ndarray,
) -> None:
    """Start the differentiators and observers on the first sample (at rest, no disturbance)."""
    act = params.model.actuators
    state.rate[:] = 0.0
    state.force_rate[:] = 0.0
    state.mismatched[:] = 0.0
    state.matched[:] = 0.0
    # element by element: an array assignment would compile numba's shape-mismatch error
    # message machinery (seconds of the loop's cold compile)
    for j in range(q.shape[0]):  # joints
        state.rate[0, j] = q[j]
        state.mismatched[j, 0] = q[j]
    for i in range(p1.shape[0]):  # valves
        work.force[i] = act.area_cap[i] * p1[i] - act.area_rod[i] * p2[i]
        state.force_rate[0, i] = work.force[i]
        state.matched[i, 0] = work.force[i]
        state.spool[i] = 0.0  # at its null, as the plant's spool (A73)
    state.started[0] = 1.0


@per_sample
def backstepping_step(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork, t: float,
    q: np.ndarray, p1: np.ndarray, p2: np.ndarray, u: np.ndarray,
) -> None:
    """One controller sample at t [s] from measured q [rad], P1, P2 [Pa]; writes u [V].

    The estimates used are those for t (built from the samples before it); once u is known,
    every estimator is advanced to the next sample with this sample's data and the held u.
    """
    backstepping_command(params, state, work, t, q, p1, p2, u)
    advance_estimators(params, state, work, q, u)


@per_sample
def backstepping_command(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork, t: float,
    q: np.ndarray, p1: np.ndarray, p2: np.ndarray, u: np.ndarray,
) -> None:
    """The first part of `backstepping_step`: u [V] for the sample at t, estimators not advanced.

    A law that changes the command before the valve (`hydftc.controllers.accommodation`)
    advances the estimators itself (`advance_estimators`) with the command they should see.
    """
    first = state.started[0] == 0.0
    if first:
        initialise(params, state, work, q, p1, p2)
    rate = state.rate[1]
    plant_kinematics(params.model, work.plant, q, rate)
    force_terms(params, work, p1, p2, rate)
    detect(params, state, work, t)
    virtual_force(params, state, work, t, q)
    if first:
        for i in range(work.alpha2.shape[0]):
            for j in range(state.alpha2_rate.shape[0]):
                state.alpha2_rate[j, i] = 0.0
            state.alpha2_rate[0, i] = work.alpha2[i]
    control_law(params, state, work, u)


# the loop calls backstepping_step(law.params, law.state, law.work, t, q, p1, p2, u)
register_law(BacksteppingLaw, backstepping_step, backstepping_estimates)
