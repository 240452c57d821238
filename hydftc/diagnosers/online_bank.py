"""The isolating diagnoser online: `residual_bank`'s chamber residuals and bank, recursively.

`ResidualBank.compiled` builds this form for the compiled loop (docs/diagnosis.md, online
section). Every `decimation` controller samples (the offline `residual_rate`):

1. the state-variable filter H = w^3/(s + w)^3 (exact zero-order-hold discretisation of its
   three-state chain, `filter_matrices`) advances q, P1, P2, the model's valve flows less the
   nominal leakage F1, F2, and every hypothesis's raw direction (the change of F1, F2 per unit
   fault, `raw_directions`: the chamber balance of `residuals.chamber_faults` and the pressure
   sensors' first-order change);
2. the chamber residuals of `hydftc.diagnosers.residuals`, per valve,
   r_A = H{F1} - A1 c_dot - V1(c) P1_dot / beta, r_B = -H{F2} + A2 c_dot - V2(c) P2_dot / beta,
   from the model's kinematics at the filtered q (c, J_v), normalised by the stated noise's
   scale per channel (`noise_scales`);
3. per valve, the exponentially forgotten Gram matrix of [r, the bulk-modulus direction, the
   hypotheses' directions] (forgetting 1 - 2/W for the W rows of the offline window: the same
   noise averaging and mean age).

Every `hop` rows after `start`, the decision of the offline bank on those sums: the bounded
nuisances of the stated model uncertainty (valve gain +-`gain_tolerance`, bulk modulus
+-30 %) are fitted and removed (box-bounded coordinate descent, `fit`); a normalised energy
per channel still above `detection_factor`^2 detects; each hypothesis is then fitted with the
nuisances, and the best one is the verdict if it explains `explained_min` of that energy and
is separated from the best other (type, location) by `margin_min` (or leaves a tenth of its
leftover), else "unknown"; `confirm` equal verdicts in a row become the alarm. Stuck and
noisy sensors are checked every sample. Not online (yet): the force balance r_F, hence no
position-sensor bias and a weaker pressure-sensor isolation than offline.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.linalg

from hydftc.actuators.hydraulics import actuator_volumes, signed_root, valve_flows
from hydftc.compiler.diagnosers import register_diagnoser
from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.diagnosers.alarms import (
    EXPLAINED,
    LOCATION,
    MAGNITUDE,
    MODE,
    MODES,
    RUNNER_EXPLAINED,
    RUNNER_LOCATION,
    RUNNER_TYPE,
    TIME,
    TYPE,
    location_code,
    type_code,
)
from hydftc.faults.catalogue import supplies
from hydftc.model.robot import Robot
from hydftc.plant.dynamics import plant_kinematics
from hydftc.plant.parameters import PlantParams, PlantWorkspace, make_workspace

#: The hypotheses of one valve, in direction order: (type, chamber or "", mode, unit of the
#: parameter, lower, upper bound in that unit). The unit conditions the fit: a unit fault's
#: direction is a secant over the catalogue's sizes where the residual is nonlinear
#: (`hypotheses.STEP_*`), exact where it is linear.
LOCAL = (
    ("internal_leakage", "", "", 1.0e-9, 0.0, 1.0e3),
    ("external_leakage", "cap", "", 1.0e-9, 0.0, 1.0e3),
    ("external_leakage", "rod", "", 1.0e-9, 0.0, 1.0e3),
    ("valve_gain_loss", "", "", 1.0, 0.0, 1.0),
    ("valve_bias", "", "", 0.1, -100.0, 100.0),
    ("pressure_sensor", "cap", "bias", 1.0e5, -40.0, 40.0),
    ("pressure_sensor", "rod", "bias", 1.0e5, -40.0, 40.0),
    ("pressure_sensor", "cap", "gain", 0.01, -50.0, 50.0),
    ("pressure_sensor", "rod", "gain", 0.01, -50.0, 50.0),
)
GAIN = 3  # the local index of the gain loss: also the gain nuisance's direction
SUPPLY_UNIT = 1.0e6  # [Pa] secant of the supply drop (catalogue: 1.84 and 3.68 MPa)
#: Block layout per valve: 0 the residual, 1 the bulk-modulus direction, 2.. the local
#: hypotheses, last the valve's supply drop.
RESIDUAL, BULK, FIRST = 0, 1, 2
SLOTS = FIRST + len(LOCAL) + 1
#: Stated bulk-modulus uncertainty: beta within +-30 % of its nominal value, so the residual
#: carries e V P_dot / beta with e = beta / beta_true - 1 in [1/1.3 - 1, 1/0.7 - 1] [-].
BULK_LOW, BULK_HIGH = 1.0 / 1.3 - 1.0, 1.0 / 0.7 - 1.0
#: Coordinate-descent sweeps of a bounded fit (3 variables per block; converged to < 1e-6 of
#: the leftover in tests against an exact bounded least squares).
SWEEPS = 12
#: Forgetting 1 - 2 / W per row for the offline window of W rows: an exponential window of
#: that weight averages the noise as the rectangular one does (2N - 1 ~ W samples' worth) and
#: has its mean age, W / 2.
FORGETTING_ROWS = 2.0
#: Rows the filters run before their outputs enter the sums: 15 time constants 1 / w, after
#: which the start-up transient (from rest on the first sample while the leg moves) is below
#: 1e-4 of its size (t^2 exp(-w t) / 2 of the triple pole).
SETTLE_TIME_CONSTANTS = 15.0
#: Pressure step of the sensor directions' secant [Pa] (`hypotheses.STEP_PRESSURE`).
PRESSURE_STEP = 1.0e5
#: Smallest noise scale of a flow residual [m^3/s] (`residual_bank.FLOW_FLOOR`).
FLOW_FLOOR = 1.0e-9
#: Consecutive equal samples of a sensor that make it stuck: 0.02 s at the paper's 5 kHz
#: (`residual_bank.STUCK_TIME`).
STUCK_TIME = 0.02  # [s]
#: Var of a second difference of white noise / its variance [-] (1 + 4 + 1).
SECOND_DIFFERENCE_GAIN = 6.0
#: Codes compiled code writes (`hydftc.diagnosers.alarms`).
UNKNOWN_CODE = float(type_code("unknown"))
STUCK_MODE, NOISE_MODE = float(MODES.index("stuck")), float(MODES.index("noise"))


class BankParams(NamedTuple):
    """Fixed for a run (build with `online_bank`).

    Attributes:
        model: The controller's nominal plant (its actuators and kinematics).
        ad: Discrete state matrix of H's three-state chain (3, 3).
        bd: Its input vector (3,).
        outputs: Rows y_f, y_f', y_f'' of the chain's state (3, 3).
        decimation: Controller samples per residual row [-].
        forgetting: Per-row weight of the past in the Gram sums [-].
        start: Time of the first decision [s].
        hop: Rows between decisions [-].
        settle: Rows the filters run before their outputs enter the sums [-].
        rows_needed: Rows after which the sums span a window [-].
        scales: Noise scale of r_A, r_B per valve (n_v, 2) [m^3/s].
        transition: Orifice laminar transition pressure [Pa].
        units: Parameter unit of each slot's hypothesis (SLOTS,).
        lower: Lower bound of each slot (SLOTS,) [unit].
        upper: Upper bound (SLOTS,).
        gain_tolerance: Bound of the valve-gain nuisance [-].
        detection: detection_factor^2 [-].
        explained_min: Smallest explained fraction of an accepted verdict [-].
        margin_min: Its smallest margin over the runner-up [-].
        leftover_ratio: Runner-up's leftover over the best's that separates them too [-].
        confirm: Equal verdicts in a row that make an alarm [-].
        codes: Type, location and mode code of each valve's slot (n_v, SLOTS, 3).
        valve_supply: Supply index of each valve (n_v,).
        supply_codes: Location code of each supply (S,).
        stuck_samples: Equal samples that make a sensor stuck [-].
        noise_std: Stated noise of each sensor (n + 2 n_v,) [rad, Pa].
        noise_factor: A sensor's noise above this times its stated noise is a burst [-].
        sensor_codes: Type, location code of each sensor (n + 2 n_v, 2).
    """

    model: PlantParams
    ad: np.ndarray
    bd: np.ndarray
    outputs: np.ndarray
    decimation: int
    forgetting: float
    start: float
    hop: int
    settle: int
    rows_needed: int
    scales: np.ndarray
    transition: float
    units: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    gain_tolerance: float
    detection: float
    explained_min: float
    margin_min: float
    leftover_ratio: float
    confirm: int
    codes: np.ndarray
    valve_supply: np.ndarray
    supply_codes: np.ndarray
    stuck_samples: int
    noise_std: np.ndarray
    noise_factor: float
    sensor_codes: np.ndarray


class BankState(NamedTuple):
    """Updated in place (n joints, n_v valves, S supplies).

    Attributes:
        counters: [samples, rows, started, streak, verdict type, location, mode] (7,).
        q: Filter states of q (n, 3).
        pressures: Filter states of P1, P2 (2, n_v, 3).
        flows: Filter states of F1, F2 (2, n_v, 3).
        directions: Filter states of each slot's raw direction on F1, F2 (n_v, SLOTS, 2, 3).
        gram: Forgotten Gram sums per valve (n_v, SLOTS, SLOTS).
        raw: This row's raw directions (n_v, SLOTS, 2), scratch.
        vector: This row's normalised block vector (SLOTS, 2), scratch.
        nu: Nuisance coefficients (n_v, 2) [gain, bulk], scratch of `fit`.
        leftover: Leftover energy per valve after the nuisances alone (n_v,), scratch.
        results: Per hypothesis [leftover, parameter] (n_v * (SLOTS - 3) + S, 2), scratch.
        last: Last sample of each sensor, and the one before (2, n + 2 n_v).
        equal: Consecutive equal samples of each sensor (n + 2 n_v,).
        curvature: Forgotten mean square second difference of each sensor (n + 2 n_v,).
        filtered: q_f, q_f' (2, n) for the kinematics, scratch.
    """

    counters: np.ndarray
    q: np.ndarray
    pressures: np.ndarray
    flows: np.ndarray
    directions: np.ndarray
    gram: np.ndarray
    raw: np.ndarray
    vector: np.ndarray
    nu: np.ndarray
    leftover: np.ndarray
    results: np.ndarray
    last: np.ndarray
    equal: np.ndarray
    curvature: np.ndarray
    filtered: np.ndarray


class OnlineBank(NamedTuple):
    """`residual_bank` as the compiled loop runs it (registered with `register_diagnoser`)."""

    params: BankParams
    state: BankState
    work: PlantWorkspace


def filter_matrices(bandwidth: float, period: float) -> tuple[np.ndarray, ...]:
    """(Ad, Bd, outputs) of H = w^3/(s+w)^3 as x1' = w(y - x1), x2' = w(x1 - x2), x3' = ...

    Exact for an input held over the period (zero-order hold). Outputs: x3 = H y,
    w (x2 - x3) = s H y, w^2 (x1 - 2 x2 + x3) = s^2 H y.
    """
    w = bandwidth
    a = np.array([[-w, 0.0, 0.0], [w, -w, 0.0], [0.0, w, -w]])
    b = np.array([w, 0.0, 0.0])
    ad = scipy.linalg.expm(a * period)
    bd = np.linalg.solve(a, (ad - np.eye(3)) @ b)
    outputs = np.array([[0.0, 0.0, 1.0], [0.0, w, -w], [w * w, -2.0 * w * w, w * w]])
    return ad, bd, outputs


def noise_gains(ad: np.ndarray, bd: np.ndarray, outputs: np.ndarray) -> np.ndarray:
    """RMS of each output for unit white noise at the input, one sample per period (3,)."""
    x, total = bd.copy(), np.zeros(3)
    for _ in range(20000):  # the impulse response decays as exp(-w t): 20000 periods suffice
        y = outputs @ x
        total += y * y
        x = ad @ x
    return np.sqrt(total)


def noise_scales(robot: Robot, model: PlantParams, gains: np.ndarray, position_noise: float,
                 pressure_noise: float) -> np.ndarray:
    """Scale of r_A, r_B per valve from the stated noise (n_v, 2) [m^3/s].

    The volume term V P_dot / beta carries the pressure noise through s H, the displacement
    term A J q_dot the position noise, at mid-stroke and mid-range: the healthy statistics the
    offline bank computes from a noise draw (`ResidualBank._noise_scale`), in closed form.
    """
    act = model.actuators
    q_mid = 0.5 * (np.asarray(robot.q_min, float) + np.asarray(robot.q_max, float))
    jv = np.abs(robot.valve_jacobian(q_mid)).sum(axis=1)  # (n_v,)
    out = np.empty((len(robot.valve_actuators), 2))
    for k, (area, volume) in enumerate(((act.area_cap, act.volume_cap),
                                        (act.area_rod, act.volume_rod))):
        pressure = volume / act.bulk_modulus * gains[1] * pressure_noise
        position = area * jv * gains[1] * position_noise
        out[:, k] = np.maximum(np.hypot(pressure, position), FLOW_FLOOR)
    return out


def _codes(robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per valve and slot (type, location, mode) codes; each valve's supply; supply codes."""
    names = list(supplies(robot))
    valve_supply = np.zeros(len(robot.valve_actuators), dtype=np.int64)
    for s, name in enumerate(names):
        valve_supply[supplies(robot)[name]] = s
    codes = np.full((len(robot.valve_actuators), SLOTS, 3), -1.0)
    for i, spec in enumerate(robot.valve_actuators):
        for k, (kind, chamber, mode, *_) in enumerate(LOCAL):
            place = f"{spec.name} {chamber}" if chamber else spec.name
            codes[i, FIRST + k] = type_code(kind), location_code(robot, place), MODES.index(mode)
        supply = f"supply {names[valve_supply[i]]}"
        codes[i, SLOTS - 1] = (type_code("supply_pressure_drop"), location_code(robot, supply),
                               0.0)
    supply_codes = np.array([location_code(robot, f"supply {n}") for n in names], dtype=float)
    return codes, valve_supply, supply_codes


def _sensor_codes(robot: Robot) -> np.ndarray:
    """(type, location) code of each sensor: the joints' positions, then P1, P2 per valve."""
    rows = [(type_code("position_sensor"), location_code(robot, j)) for j in robot.joint_names]
    for chamber in ("cap", "rod"):
        rows += [(type_code("pressure_sensor"), location_code(robot, f"{s.name} {chamber}"))
                 for s in robot.valve_actuators]
    return np.array(rows, dtype=float)


def online_bank(robot: Robot, model: PlantParams, period: float, p: dict) -> OnlineBank:
    """The online bank for `robot` on the controller's `model`, sampled every `period` [s].

    Args:
        robot: The robot's declared model.
        model: The controller's compiled nominal plant.
        period: Controller period T [s].
        p: `ResidualBank`'s validated parameters (the offline schema).
    """
    decimation = max(1, round(1.0 / (p["residual_rate"] * period)))
    step = decimation * period
    ad, bd, outputs = filter_matrices(p["filter_bandwidth"], step)
    width = max(2, round(p["window"] / step))
    n, n_v = robot.n, len(robot.valve_actuators)
    codes, valve_supply, supply_codes = _codes(robot)
    units = np.ones(SLOTS)
    lower, upper = np.zeros(SLOTS), np.zeros(SLOTS)
    for k, (_, _, _, unit, low, high) in enumerate(LOCAL):
        units[FIRST + k], lower[FIRST + k], upper[FIRST + k] = unit, low, high
    units[-1], upper[-1] = SUPPLY_UNIT, float(np.max(model.actuators.supply_pressure)) / 1e6
    lower[FIRST + GAIN] = -p["gain_tolerance"]  # a gain loss within tolerance is healthy
    sensors = n + 2 * n_v
    settle = math.ceil(SETTLE_TIME_CONSTANTS / (p["filter_bandwidth"] * step))
    params = BankParams(
        model, ad, bd, outputs, decimation, 1.0 - FORGETTING_ROWS / width, float(p["start"]),
        max(1, round(p["step"] / step)), settle, settle + width,
        noise_scales(robot, model, noise_gains(ad, bd, outputs), p["position_noise"],
                     p["pressure_noise"]),
        float(p["orifice_transition"]), units, lower, upper, float(p["gain_tolerance"]),
        float(p["detection_factor"]) ** 2, float(p["explained_min"]), float(p["margin_min"]),
        10.0, int(p["confirm_windows"]), codes, valve_supply, supply_codes,
        max(2, round(STUCK_TIME / period)),
        np.array([p["position_noise"]] * n + [p["pressure_noise"]] * 2 * n_v),
        float(p["noise_factor"]), _sensor_codes(robot),
    )
    hypotheses = n_v * (SLOTS - FIRST - 1) + len(supply_codes)
    state = BankState(
        np.zeros(7), np.zeros((n, 3)), np.zeros((2, n_v, 3)), np.zeros((2, n_v, 3)),
        np.zeros((n_v, SLOTS, 2, 3)), np.zeros((n_v, SLOTS, SLOTS)), np.zeros((n_v, SLOTS, 2)),
        np.zeros((SLOTS, 2)), np.zeros((n_v, 2)), np.zeros(n_v), np.zeros((hypotheses, 2)),
        np.zeros((2, sensors)), np.zeros(sensors), np.zeros(sensors), np.zeros((2, n)),
    )
    return OnlineBank(params, state, make_workspace(model))


# --------------------------------------------------------------------------- per sample
@per_sample_inline
def advance(params: BankParams, x: np.ndarray, y: float, first: bool) -> None:
    """One step of H's chain state x (3,) with input y (at rest on y at the first row)."""
    if first:
        x[0], x[1], x[2] = y, y, y
    a, b = params.ad, params.bd
    x0 = a[0, 0] * x[0] + b[0] * y
    x1 = a[1, 0] * x[0] + a[1, 1] * x[1] + b[1] * y
    x2 = a[2, 0] * x[0] + a[2, 1] * x[1] + a[2, 2] * x[2] + b[2] * y
    x[0], x[1], x[2] = x0, x1, x2


@per_sample_inline
def output(params: BankParams, x: np.ndarray, k: int) -> float:
    """Output k (0: H y, 1: s H y, 2: s^2 H y) of the chain state x."""
    o = params.outputs
    return o[k, 0] * x[0] + o[k, 1] * x[1] + o[k, 2] * x[2]


@per_sample_inline
def flows(params: BankParams, i: int, u: float, p1: float, p2: float, gain: float,
          supply: float) -> tuple[float, float]:
    """(Q1 - Q0, Q2 - Q0) of valve i's model with this gain and supply [m^3/s]."""
    act = params.model.actuators
    q1, q2 = valve_flows(u, p1, p2, gain, supply, act.return_pressure[i], params.transition)
    leak = act.leakage_nominal[i] * (p1 - p2)
    return q1 - leak, q2 - leak


@per_sample
def raw_directions(params: BankParams, state: BankState, i: int, u: float, p1: float,
                   p2: float) -> tuple[float, float]:
    """Valve i's raw flows (F1, F2), and each slot's change of (r_A, r_B) per unit fault."""
    act = params.model.actuators
    k_v, ps, pr, tr = act.valve_gain[i], act.supply_pressure[i], act.return_pressure[i], \
        params.transition
    f1, f2 = flows(params, i, u, p1, p2, k_v, ps)
    raw = state.raw[i]
    leak = signed_root(p1 - p2, tr) * 1.0e-9
    raw[FIRST, 0], raw[FIRST, 1] = leak, -leak
    raw[FIRST + 1, 0], raw[FIRST + 1, 1] = signed_root(p1 - pr, tr) * 1.0e-9, 0.0
    raw[FIRST + 2, 0], raw[FIRST + 2, 1] = 0.0, signed_root(p2 - pr, tr) * 1.0e-9
    q1, q2 = valve_flows(u, p1, p2, k_v, ps, pr, tr)
    raw[FIRST + GAIN, 0], raw[FIRST + GAIN, 1] = q1, -q2
    b1, b2 = flows(params, i, u + 0.1, p1, p2, k_v, ps)
    raw[FIRST + 4, 0], raw[FIRST + 4, 1] = f1 - b1, b2 - f2
    c1, _ = flows(params, i, u, p1 + PRESSURE_STEP, p2, k_v, ps)
    _, c2 = flows(params, i, u, p1, p2 + PRESSURE_STEP, k_v, ps)
    d1, d2 = (c1 - f1) / PRESSURE_STEP, (c2 - f2) / PRESSURE_STEP  # dF/dP [m^3/(s Pa)]
    raw[FIRST + 5, 0], raw[FIRST + 5, 1] = d1 * 1.0e5, 0.0
    raw[FIRST + 6, 0], raw[FIRST + 6, 1] = 0.0, -d2 * 1.0e5
    raw[FIRST + 7, 0], raw[FIRST + 7, 1] = d1 * p1 * 0.01, 0.0  # the volume term: in `row`
    raw[FIRST + 8, 0], raw[FIRST + 8, 1] = 0.0, -d2 * p2 * 0.01
    s1, s2 = flows(params, i, u, p1, p2, k_v, ps - SUPPLY_UNIT)
    raw[SLOTS - 1, 0], raw[SLOTS - 1, 1] = f1 - s1, s2 - f2
    return f1, f2


@per_sample
def filter_row(params: BankParams, state: BankState, q: np.ndarray, p1: np.ndarray,
               p2: np.ndarray, u: np.ndarray) -> None:
    """Advance every filter by one row on this sample's measurements and command."""
    first = state.counters[1] == 0.0
    for j in range(q.shape[0]):  # joints
        advance(params, state.q[j], q[j], first)
    for i in range(u.shape[0]):  # valves
        f1, f2 = raw_directions(params, state, i, u[i], p1[i], p2[i])
        advance(params, state.pressures[0, i], p1[i], first)
        advance(params, state.pressures[1, i], p2[i], first)
        advance(params, state.flows[0, i], f1, first)
        advance(params, state.flows[1, i], f2, first)
        for k in range(FIRST, SLOTS):
            advance(params, state.directions[i, k, 0], state.raw[i, k, 0], first)
            advance(params, state.directions[i, k, 1], state.raw[i, k, 1], first)


@per_sample
def accumulate(params: BankParams, state: BankState, work: PlantWorkspace) -> None:
    """This row's normalised residuals and directions into the forgotten Gram sums."""
    n, n_v = state.q.shape[0], state.flows.shape[1]  # joints, valves
    for j in range(n):
        state.filtered[0, j] = output(params, state.q[j], 0)
        state.filtered[1, j] = output(params, state.q[j], 1)
    plant_kinematics(params.model, work, state.filtered[0], state.filtered[1])
    act = params.model.actuators
    lam = params.forgetting
    for i in range(n_v):
        c_dot = 0.0
        for j in range(n):
            c_dot += work.jacobian[i, j] * state.filtered[1, j]
        v1, v2 = actuator_volumes(act, i, work.length[i])
        volume1 = v1 * output(params, state.pressures[0, i], 1) / act.bulk_modulus[i]
        volume2 = v2 * output(params, state.pressures[1, i], 1) / act.bulk_modulus[i]
        vec = state.vector
        vec[RESIDUAL, 0] = output(params, state.flows[0, i], 0) - act.area_cap[i] * c_dot \
            - volume1
        vec[RESIDUAL, 1] = -output(params, state.flows[1, i], 0) + act.area_rod[i] * c_dot \
            - volume2
        vec[BULK, 0], vec[BULK, 1] = volume1, volume2
        for k in range(FIRST, SLOTS):
            vec[k, 0] = output(params, state.directions[i, k, 0], 0)
            vec[k, 1] = output(params, state.directions[i, k, 1], 0)
        vec[FIRST + 7, 0] -= 0.01 * volume1  # gain error: P_dot scales too
        vec[FIRST + 8, 1] -= 0.01 * volume2
        for a in range(SLOTS):
            vec[a, 0] /= params.scales[i, 0]
            vec[a, 1] /= params.scales[i, 1]
        for a in range(SLOTS):
            for b in range(a, SLOTS):
                g = lam * state.gram[i, a, b] + vec[a, 0] * vec[b, 0] + vec[a, 1] * vec[b, 1]
                state.gram[i, a, b] = g
                state.gram[i, b, a] = g


@per_sample_inline
def clip(value: float, low: float, high: float) -> float:
    """`value` within [low, high]."""
    return min(max(value, low), high)


@per_sample
def block_leftover(params: BankParams, state: BankState, i: int, slot: int, theta: float) \
        -> float:
    """Valve i's energy left by theta on `slot` (-1: none) and its nuisances, fitted given theta.

    Coordinate descent over the gain and bulk nuisances (bounded); the gain nuisance is off
    for the gain-loss slot, whose own parameter is the gain. Leaves them in state.nu[i].
    """
    g = state.gram[i]
    gain_on = slot != FIRST + GAIN
    nu_g, nu_b = 0.0, 0.0
    z_g, z_b = g[RESIDUAL, FIRST + GAIN], g[RESIDUAL, BULK]
    if slot >= 0:
        z_g -= theta * g[slot, FIRST + GAIN]
        z_b -= theta * g[slot, BULK]
    for _ in range(SWEEPS):
        if gain_on and g[FIRST + GAIN, FIRST + GAIN] > 0.0:
            nu_g = clip((z_g - nu_b * g[BULK, FIRST + GAIN]) / g[FIRST + GAIN, FIRST + GAIN],
                        -params.gain_tolerance, params.gain_tolerance)
        if g[BULK, BULK] > 0.0:
            nu_b = clip((z_b - nu_g * g[BULK, FIRST + GAIN]) / g[BULK, BULK], BULK_LOW,
                        BULK_HIGH)
    state.nu[i, 0], state.nu[i, 1] = nu_g, nu_b
    e = g[RESIDUAL, RESIDUAL] - 2.0 * (nu_g * g[RESIDUAL, FIRST + GAIN] + nu_b * g[RESIDUAL, BULK])
    e += nu_g * nu_g * g[FIRST + GAIN, FIRST + GAIN] + nu_b * nu_b * g[BULK, BULK] \
        + 2.0 * nu_g * nu_b * g[BULK, FIRST + GAIN]
    if slot >= 0:
        e += theta * theta * g[slot, slot] - 2.0 * theta * (
            g[RESIDUAL, slot] - nu_g * g[slot, FIRST + GAIN] - nu_b * g[slot, BULK])
    return e


@per_sample
def fit(params: BankParams, state: BankState, valve: int, supply: int, slot: int) \
        -> tuple[float, float]:
    """(leftover energy of every valve, parameter) of one hypothesis with the nuisances.

    A valve's own hypothesis (valve >= 0) acts on its block; a supply drop (supply >= 0) on
    the blocks of its valves, one shared parameter; the others keep their nuisance-only
    leftover (state.leftover).
    """
    theta = 0.0
    for _ in range(SWEEPS):
        numerator, denominator = 0.0, 0.0
        for i in range(state.leftover.shape[0]):
            if i == valve or (supply >= 0 and params.valve_supply[i] == supply):
                block_leftover(params, state, i, slot, theta)
                g = state.gram[i]
                numerator += g[RESIDUAL, slot] - state.nu[i, 0] * g[slot, FIRST + GAIN] \
                    - state.nu[i, 1] * g[slot, BULK]
                denominator += g[slot, slot]
        if denominator > 0.0:
            theta = clip(numerator / denominator, params.lower[slot], params.upper[slot])
    total = 0.0
    for i in range(state.leftover.shape[0]):
        if i == valve or (supply >= 0 and params.valve_supply[i] == supply):
            total += block_leftover(params, state, i, slot, theta)
        else:
            total += state.leftover[i]
    return total, theta


@per_sample
def write_alarm(params: BankParams, state: BankState, t: float, alarm: np.ndarray,
                codes: np.ndarray, magnitude: float, explained: float, runner: np.ndarray,
                runner_explained: float) -> None:
    """Confirm the verdict `codes` (type, location, mode): the alarm after `confirm` in a row."""
    c = state.counters
    same = c[4] == codes[0] and c[5] == codes[1] and c[6] == codes[2]
    c[3] = c[3] + 1.0 if same else 1.0
    c[4], c[5], c[6] = codes[0], codes[1], codes[2]
    if c[3] < params.confirm:
        return
    if alarm[TYPE] != codes[0] or alarm[LOCATION] != codes[1] or alarm[MODE] != codes[2]:
        alarm[TIME] = t  # a new verdict: its time; an unchanged one keeps it
    alarm[TYPE], alarm[LOCATION], alarm[MODE] = codes[0], codes[1], codes[2]
    alarm[MAGNITUDE], alarm[EXPLAINED] = magnitude, explained
    alarm[RUNNER_TYPE], alarm[RUNNER_LOCATION] = runner[0], runner[1]
    alarm[RUNNER_EXPLAINED] = runner_explained


@per_sample
def decide(params: BankParams, state: BankState, t: float, alarm: np.ndarray) -> None:
    """The decision on the current sums (module docstring)."""
    n_v = state.leftover.shape[0]
    total, largest = 0.0, 0.0
    for i in range(n_v):
        state.leftover[i] = block_leftover(params, state, i, -1, 0.0)
        total += state.leftover[i]
        largest = max(largest, state.leftover[i])
    energy = largest * (1.0 - params.forgetting) / 2.0  # per row and channel of a valve
    if energy <= params.detection:
        state.counters[3] = 0.0  # healthy: the streak restarts
        return
    h = 0
    for i in range(n_v):
        for slot in range(FIRST, SLOTS - 1):
            state.results[h, 0], state.results[h, 1] = fit(params, state, i, -1, slot)
            h += 1
    for s in range(params.supply_codes.shape[0]):
        state.results[h, 0], state.results[h, 1] = fit(params, state, -1, s, SLOTS - 1)
        h += 1
    verdict(params, state, t, total, alarm)


@per_sample_inline
def hypothesis_codes(params: BankParams, h: int) -> tuple[int, int]:
    """(valve, slot) of hypothesis h; a supply's: (its first valve, the supply slot)."""
    per_valve = SLOTS - FIRST - 1
    n_v = params.codes.shape[0]
    if h < n_v * per_valve:
        return h // per_valve, FIRST + h % per_valve
    s = h - n_v * per_valve
    for i in range(n_v):
        if params.valve_supply[i] == s:
            return i, SLOTS - 1
    return 0, SLOTS - 1


@per_sample
def verdict(params: BankParams, state: BankState, t: float, total: float,
            alarm: np.ndarray) -> None:
    """Best hypothesis, runner-up of another (type, location); accepted, else unknown.

    As the offline `hypotheses.fit_window`: the stated noise's expected energy (one per row
    and channel) is not counted against a hypothesis, explained = 1 - (E_k - noise) /
    (E_0 - noise), and a runner-up leaving at least the noise's energy and ten times the
    best's separates them too.
    """
    noise = 2.0 * state.leftover.shape[0] / (1.0 - params.forgetting)
    best, best_left = -1, math.inf
    for h in range(state.results.shape[0]):
        if state.results[h, 0] < best_left:
            best, best_left = h, state.results[h, 0]
    bi, bs = hypothesis_codes(params, best)
    bcodes = params.codes[bi, bs]
    runner, runner_left = -1, math.inf
    for h in range(state.results.shape[0]):
        i, s = hypothesis_codes(params, h)
        other = params.codes[i, s, 0] != bcodes[0] or params.codes[i, s, 1] != bcodes[1]
        if other and state.results[h, 0] < runner_left:
            runner, runner_left = h, state.results[h, 0]
    ri, rs = hypothesis_codes(params, runner)
    denominator = max(total - noise, 1e-12 * noise)
    explained = 1.0 - max(best_left - noise, 0.0) / denominator
    second = 1.0 - max(runner_left - noise, 0.0) / denominator
    left_best = max(best_left - noise, 0.0) / noise
    left_runner = max(runner_left - noise, 0.0) / noise
    separated = explained - second >= params.margin_min or (
        left_runner >= 1.0 and left_runner >= params.leftover_ratio * left_best)
    theta = state.results[best, 1]
    magnitude = theta * params.units[bs]
    if bs == FIRST + GAIN:
        magnitude = 1.0 - theta  # the remaining factor, as the catalogue states a gain loss
    runner_codes = params.codes[ri, rs]
    if explained >= params.explained_min and separated:
        write_alarm(params, state, t, alarm, bcodes, magnitude, explained, runner_codes[:2],
                    second)
    else:
        write_unknown(params, state, t, alarm, explained, bcodes, explained)


@per_sample
def write_unknown(params: BankParams, state: BankState, t: float, alarm: np.ndarray,
                  explained: float, best: np.ndarray, best_explained: float) -> None:
    """An "unknown" verdict, the best hypothesis as its runner-up."""
    c = state.counters
    same = c[4] == UNKNOWN_CODE and c[5] == -1.0 and c[6] == 0.0
    c[3] = c[3] + 1.0 if same else 1.0
    c[4], c[5], c[6] = UNKNOWN_CODE, -1.0, 0.0
    if c[3] < params.confirm:
        return
    if alarm[TYPE] != UNKNOWN_CODE:
        alarm[TIME] = t
    alarm[TYPE], alarm[LOCATION], alarm[MODE] = UNKNOWN_CODE, -1.0, 0.0
    alarm[MAGNITUDE], alarm[EXPLAINED] = math.nan, explained
    alarm[RUNNER_TYPE], alarm[RUNNER_LOCATION] = best[0], best[1]
    alarm[RUNNER_EXPLAINED] = best_explained


@per_sample
def signal_checks(params: BankParams, state: BankState, t: float, q: np.ndarray,
                  p1: np.ndarray, p2: np.ndarray, alarm: np.ndarray) -> bool:
    """Stuck and noisy sensors, every sample; True if one is the verdict (alarm written)."""
    n, n_v = q.shape[0], p1.shape[0]
    lam = params.forgetting ** (1.0 / params.decimation)
    found = -1
    mode = 0.0
    for s in range(n + 2 * n_v):
        y = q[s] if s < n else (p1[s - n] if s < n + n_v else p2[s - n - n_v])
        seen = state.counters[0]
        state.equal[s] = state.equal[s] + 1.0 if seen > 0.0 and y == state.last[0, s] else 0.0
        if seen > 1.0:
            d2 = y - 2.0 * state.last[0, s] + state.last[1, s]
            state.curvature[s] = lam * state.curvature[s] + (1.0 - lam) * d2 * d2
        state.last[1, s], state.last[0, s] = state.last[0, s], y
        std = params.noise_std[s]
        if found < 0 and state.equal[s] >= params.stuck_samples:
            found, mode = s, STUCK_MODE
        elif found < 0 and std > 0.0 and seen * (1.0 - lam) > 1.0 and \
                state.curvature[s] / SECOND_DIFFERENCE_GAIN > (params.noise_factor * std) ** 2:
            found, mode = s, NOISE_MODE
    if found < 0:
        return False
    if alarm[TYPE] != params.sensor_codes[found, 0] or alarm[LOCATION] != \
            params.sensor_codes[found, 1] or alarm[MODE] != mode:
        alarm[TIME] = t
    alarm[TYPE], alarm[LOCATION], alarm[MODE] = params.sensor_codes[found, 0], \
        params.sensor_codes[found, 1], mode
    alarm[MAGNITUDE], alarm[EXPLAINED] = math.nan, 1.0
    alarm[RUNNER_TYPE], alarm[RUNNER_LOCATION], alarm[RUNNER_EXPLAINED] = math.nan, math.nan, \
        math.nan
    return True


@per_sample
def online_bank_step(
    params: BankParams, state: BankState, work: PlantWorkspace, t: float, q: np.ndarray,
    p1: np.ndarray, p2: np.ndarray, u: np.ndarray, supply: np.ndarray, switch: np.ndarray,
    alarm: np.ndarray,
) -> None:
    """One controller sample of the online bank (module docstring)."""
    c = state.counters
    stuck = signal_checks(params, state, t, q, p1, p2, alarm)
    due = int(c[0]) % params.decimation == 0
    c[0] += 1.0
    if not due:
        return
    filter_row(params, state, q, p1, p2, u)
    c[1] += 1.0
    rows = int(c[1])
    if rows <= params.settle:
        return
    accumulate(params, state, work)
    if stuck or t < params.start or rows < params.rows_needed or rows % params.hop != 0:
        return
    decide(params, state, t, alarm)


register_diagnoser(OnlineBank, online_bank_step)
