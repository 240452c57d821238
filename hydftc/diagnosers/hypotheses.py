"""The hypothesis bank: one fault direction per (fault type, location), fitted by least squares.

Each hypothesis k says "the residuals r(t) are theta_k phi_k(t) plus noise", with phi_k the
first-order change of the structured residuals (`hydftc.diagnosers.residuals`) per unit of the
fault's parameter, evaluated along the measured trajectory:

* plant faults (internal and external leakage, supply drop, valve gain loss, valve bias): the
  filtered change of the chamber balances, `residuals.chamber_faults` of a unit fault;
* sensor faults (position bias, pressure bias, pressure gain error): the change of every
  residual when the measurement is perturbed by a unit fault, through the whole residual
  pipeline (filter, flows, kinematics).

Fitting each direction on its own over a window and comparing how much of the residual energy
each explains is parameter-estimation isolation (D. Yu, Control Eng. Practice 5(9), 1997: faults
of the same state-space direction are told apart by their time courses), with a bounded
nuisance for the declared model uncertainty (the valve-gain tolerance: its direction is that of a
gain loss, bounded; Gayaka & Yao, IFAC World Congress 2008, derive thresholds from such bounds).
Directions per fault type follow the fault signature matrix of Blanke, Kinnaert, Lunze and
Staroswiecki, "Diagnosis and Fault-Tolerant Control" (Springer), applied to this model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from hydftc.actuators.hydraulics import chamber_volumes
from hydftc.diagnosers.base import Measurements
from hydftc.diagnosers.residuals import (
    Kinematics,
    ResidualModel,
    Residuals,
    chamber_faults,
    filter_signals,
    kinematics,
    raw_flows,
    residuals,
)
from hydftc.diagnosers.state_variable_filter import StateVariableFilter, derivatives
from hydftc.faults.catalogue import CHAMBERS, supplies
from hydftc.model.robot import Robot

#: Size of the fault a direction is taken from [unit of the parameter]: a secant over the
#: catalogue's sizes where the residual is nonlinear in the parameter (supply drop: the
#: sqrt of the supply margin; valve bias: the orifice's sign change), exact where it is linear.
STEP_LEAKAGE = 1.0e-9  # [m^3/(s sqrt(Pa))] (linear)
STEP_SUPPLY = 1.0e6  # [Pa] (catalogue: 1.84 and 3.68 MPa)
STEP_GAIN = 1.0  # [-] loss (linear)
STEP_BIAS = 0.1  # [V] (catalogue: 0.23 and 0.66 V)
STEP_POSITION = 1.0e-3  # [rad] (catalogue: 5 and 20 mrad)
STEP_PRESSURE = 1.0e5  # [Pa] (catalogue: 0.32 and 1.6 MPa)
STEP_PRESSURE_GAIN = 0.01  # [-] (catalogue: -0.05 and -0.2)
#: Range over which a sensor fault's first-order direction is trusted, |parameter| <= range:
#: the residuals are nonlinear in q (gravity, levers) and a larger fitted bias is a linear
#: model's extrapolation, not a plausible sensor fault (catalogue: up to 20 mrad, 1.6 MPa, 20 %).
RANGE_POSITION = 0.05  # [rad]
RANGE_PRESSURE = 4.0e6  # [Pa]
RANGE_PRESSURE_GAIN = 0.5  # [-]


@dataclass(frozen=True)
class Hypothesis:
    """One fault hypothesis: a direction in the stacked residuals and its parameter's bounds.

    Attributes:
        fault_type: Registered fault type name.
        location: Actuator, chamber ("knee_cylinder cap"), joint or supply ("supply main").
        mode: Sensor-fault mode ("bias", "gain") or "".
        direction: Change of the stacked residuals per unit parameter (R, C).
        lower: Lower bound of the parameter (physical sign).
        upper: Upper bound.
        magnitude_offset: magnitude = offset + scale * parameter (in the type's unit).
        magnitude_scale: See magnitude_offset.
        valve: The valve whose gain nuisance this hypothesis replaces (a gain loss), or -1.
    """

    fault_type: str
    location: str
    mode: str
    direction: np.ndarray
    lower: float
    upper: float
    magnitude_offset: float = 0.0
    magnitude_scale: float = 1.0
    valve: int = -1

    @property
    def label(self) -> str:
        """"type location" (with the mode for a sensor)."""
        mode = f" ({self.mode})" if self.mode else ""
        return f"{self.fault_type} {self.location}{mode}"

    def magnitude(self, parameter: float) -> float:
        """The fault's size in its type's unit for the fitted parameter."""
        return self.magnitude_offset + self.magnitude_scale * parameter


class Pipeline:
    """The residuals of one run and of its perturbed copies, sharing what does not change."""

    def __init__(self, robot: Robot, model: ResidualModel, filt: StateVariableFilter,
                 meas: Measurements, rows: np.ndarray, force: bool) -> None:
        """Compute the base residuals of `meas` at `rows` (force: whether r_F is used)."""
        self.robot, self.model, self.filt = robot, model, filt
        self.meas, self.rows, self.force = meas, rows, force
        self.flows = raw_flows(model, meas)
        self.signals = filter_signals(model, filt, meas, rows, self.flows)
        self.kin = kinematics(robot, self.signals.q, self.signals.qd)
        self.base = residuals(model, meas.time, self.signals, self.kin)

    def stacked(self, res: Residuals) -> np.ndarray:
        """The residuals as the bank's columns (R, C)."""
        return res.stacked(self.force)

    def channel_names(self) -> list[str]:
        """A name per stacked column: "r_A knee_cylinder", "r_F knee_fe", ..."""
        valves = [spec.name for spec in self.robot.valve_actuators]
        names = [f"r_A {v}" for v in valves] + [f"r_B {v}" for v in valves]
        names += [f"r_F {j}" for j in self.robot.joint_names] if self.force else []
        return names + ([f"r_P {v}" for v in valves] if self.meas.supply_pressure is not None
                        else [])

    def rerun(self, meas: Measurements, kin: Kinematics | None = None) -> np.ndarray:
        """Stacked residuals of perturbed measurements (kin: reuse, else recompute)."""
        sig = filter_signals(self.model, self.filt, meas, self.rows)
        kin = kinematics(self.robot, sig.q, sig.qd) if kin is None else kin
        return self.stacked(residuals(self.model, meas.time, sig, kin))

    def chamber_direction(self, step: float, **fault: np.ndarray) -> np.ndarray:
        """Filtered change of the stacked residuals per unit of a plant fault (R, C)."""
        d_a, d_b = chamber_faults(self.model, self.meas, **fault)
        f_a, f_b = derivatives(self.filt, d_a, 1)[0], derivatives(self.filt, d_b, 1)[0]
        out = np.zeros_like(self.stacked(self.base))
        n_v = d_a.shape[1]
        out[:, :n_v], out[:, n_v:2 * n_v] = f_a[self.rows], f_b[self.rows]
        return out / step


def _unit(n: int, i: int, value: float, empty: float = 0.0) -> np.ndarray:
    out = np.full(n, empty)
    out[i] = value
    return out


def plant_hypotheses(pipe: Pipeline) -> list[Hypothesis]:
    """Internal and external leakage, gain loss and bias per valve; a drop per supply."""
    robot = pipe.robot
    n_v = len(robot.valve_actuators)
    out = []
    for i, spec in enumerate(robot.valve_actuators):
        name = spec.name
        out.append(Hypothesis("internal_leakage", name, "", pipe.chamber_direction(
            STEP_LEAKAGE, internal=_unit(n_v, i, STEP_LEAKAGE)), 0.0, np.inf))
        for chamber in CHAMBERS:
            key = "external_cap" if chamber == "cap" else "external_rod"
            out.append(Hypothesis("external_leakage", f"{name} {chamber}", "",
                                  pipe.chamber_direction(STEP_LEAKAGE, **{
                                      key: _unit(n_v, i, STEP_LEAKAGE)}), 0.0, np.inf))
        out.append(Hypothesis("valve_gain_loss", name, "", pipe.chamber_direction(
            STEP_GAIN, gain_factor=_unit(n_v, i, 1.0 - STEP_GAIN, 1.0)), 0.0, 1.0,
            magnitude_offset=1.0, magnitude_scale=-1.0, valve=i))
        out.append(Hypothesis("valve_bias", name, "", pipe.chamber_direction(
            STEP_BIAS, bias=_unit(n_v, i, STEP_BIAS)), -np.inf, np.inf))
    for supply, members in supplies(robot).items():
        drop = np.zeros(n_v)
        drop[members] = STEP_SUPPLY
        direction = pipe.chamber_direction(STEP_SUPPLY, supply_drop=drop)
        if pipe.meas.supply_pressure is not None:  # r_P = P_s,measured - P_s,nominal
            direction[:, -n_v:][:, members] = -1.0
        out.append(Hypothesis("supply_pressure_drop", f"supply {supply}", "", direction,
                              0.0, np.inf))
    return out


def sensor_hypotheses(pipe: Pipeline) -> list[Hypothesis]:
    """Position bias per joint; pressure bias and gain error per chamber (and supply) sensor."""
    meas, base = pipe.meas, pipe.stacked(pipe.base)
    out = []
    for j, joint in enumerate(pipe.robot.joint_names):
        q = meas.q.copy()
        q[:, j] += STEP_POSITION
        shifted = pipe.signals.q.copy()
        shifted[:, j] += STEP_POSITION  # H has unit DC gain: the filtered q shifts as much
        kin = kinematics(pipe.robot, shifted, pipe.signals.qd)
        direction = (pipe.rerun(meas._replace(q=q), kin) - base) / STEP_POSITION
        out.append(Hypothesis("position_sensor", joint, "bias", direction, -RANGE_POSITION,
                              RANGE_POSITION))
    for i, spec in enumerate(pipe.robot.valve_actuators):
        for chamber, field in zip(CHAMBERS, ("p1", "p2"), strict=True):
            out += _pressure_hypotheses(pipe, base, "pressure_sensor", f"{spec.name} {chamber}",
                                        field, i)
        if meas.supply_pressure is not None:  # its port's r_P only; bias alone (A130)
            out += _pressure_hypotheses(pipe, base, "supply_sensor", spec.name,
                                        "supply_pressure", i, modes=("bias",))
    return out


def _pressure_hypotheses(pipe: Pipeline, base: np.ndarray, fault_type: str, location: str,
                         field: str, i: int, modes: tuple[str, ...] = ("bias", "gain")) \
        -> list[Hypothesis]:
    """Bias and gain error of the pressure sensor `field` (a Measurements field), column i."""
    out = []
    for mode, step, bound in (("bias", STEP_PRESSURE, RANGE_PRESSURE),
                              ("gain", STEP_PRESSURE_GAIN, RANGE_PRESSURE_GAIN)):
        if mode not in modes:
            continue
        p = getattr(pipe.meas, field).copy()
        p[:, i] += step if mode == "bias" else step * p[:, i]
        direction = (pipe.rerun(pipe.meas._replace(**{field: p}), pipe.kin) - base) / step
        out.append(Hypothesis(fault_type, location, mode, direction, -bound, bound))
    return out


def gain_nuisance(pipe: Pipeline) -> np.ndarray:
    """The valve-gain uncertainty's direction per valve (R, C, n_v): a unit gain *excess*."""
    n_v = len(pipe.robot.valve_actuators)
    columns = [-pipe.chamber_direction(STEP_GAIN, gain_factor=_unit(n_v, i, 1.0 - STEP_GAIN,
                                                                      1.0))
               for i in range(n_v)]
    return np.stack(columns, axis=-1)


def model_nuisance(pipe: Pipeline) -> np.ndarray:
    """The bulk-modulus and link-mass uncertainty's directions (R, C, n_v + n).

    Per valve, a relative error of 1/beta: r_A = V1 P1' / beta and r_B = V2 P2' / beta per unit
    (beta_true = s beta: r_A, r_B change by (1/s - 1) times these). Per joint, a relative error
    of its inertial terms: r_F of the joint changes by M q'' + C q' + g of that row per unit (a
    link mass scales its rows' terms; one scale per row bounds them, A134). With r_F dropped
    (an unknown load) the joint columns are zero.
    """
    act, sig, kin = pipe.model.actuators, pipe.signals, pipe.kin
    v1, v2 = chamber_volumes.py_func(
        kin.c, act.mid_length, act.volume_gain * act.area_cap, act.volume_gain * act.area_rod,
        act.volume_cap, act.volume_rod)
    base = pipe.stacked(pipe.base)
    rows, channels = base.shape
    n_v, n = v1.shape[1], pipe.robot.n
    out = np.zeros((rows, channels, n_v + n))
    for i in range(n_v):
        out[:, i, i] = v1[:, i] * sig.p1d[:, i] / act.bulk_modulus[i]
        out[:, n_v + i, i] = v2[:, i] * sig.p2d[:, i] / act.bulk_modulus[i]
    if pipe.force:
        inertial = np.einsum("rjk,rk->rj", kin.mass, sig.qdd) + kin.bias  # (R, n)
        for j in range(n):
            out[:, 2 * n_v + j, n_v + j] = inertial[:, j]
    return out


def nuisance_bounds(n_v: int, n: int, gain: float, bulk: float, mass: float) \
        -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the nuisance parameters [gain (n_v), 1/beta (n_v), inertia (n)] [-].

    A gain within +-gain, a bulk modulus within a factor 1 +- bulk (so 1/s - 1 within
    [1/(1 + bulk) - 1, 1/(1 - bulk) - 1]), inertial terms within +-mass.
    """
    high_bulk = 1.0 / (1.0 - bulk) - 1.0 if bulk < 1.0 else np.inf
    lower = np.r_[np.full(n_v, -gain), np.full(n_v, 1.0 / (1.0 + bulk) - 1.0), np.full(n, -mass)]
    upper = np.r_[np.full(n_v, gain), np.full(n_v, high_bulk), np.full(n, mass)]
    return lower, upper


@dataclass(frozen=True)
class WindowFit:
    """The bank's fit over one window.

    Attributes:
        parameters: Fitted parameter per hypothesis (K,).
        explained: Explained fraction per hypothesis (K,) [-].
        leftover: Energy each hypothesis leaves beyond the stated noise's, in units of the
            noise's energy (K,) [-] (0: it explains everything but noise).
        unexplained: Normalised residual energy left by the nuisance alone, per channel
            (C,) [-] (1: as much as the stated noise).
    """

    parameters: np.ndarray
    explained: np.ndarray
    leftover: np.ndarray
    unexplained: np.ndarray


def _bounded_fit(columns: np.ndarray, target: np.ndarray, lower: np.ndarray,
                 upper: np.ndarray) -> tuple[np.ndarray, float]:
    """Bounded least squares: (parameters, residual energy)."""
    scale = np.linalg.norm(columns, axis=0)
    scale[scale == 0.0] = 1.0
    fit = lsq_linear(columns / scale, target, bounds=(lower * scale, upper * scale))
    theta = fit.x / scale
    left = target - columns @ theta
    return theta, float(left @ left)


def fit_window(
    z: np.ndarray, directions: list[np.ndarray], nuisance: np.ndarray,
    bound: float | tuple[np.ndarray, np.ndarray], hypotheses: list[Hypothesis],
) -> WindowFit:
    """Fit every hypothesis over one window of normalised residuals.

    Args:
        z: Residuals over the window divided by their noise scale (W, C) [-].
        directions: Each hypothesis' direction over the window, normalised alike (W, C).
        nuisance: The nuisance over the window, normalised alike (W, C, m): the valve gains
            first (n_v columns), then any other (`model_nuisance`).
        bound: The nuisance's bounds: |delta| <= bound [-] for every column, or (lower,
            upper) per column (`nuisance_bounds`).
        hypotheses: The hypotheses (their bounds and nuisance valve).

    Returns:
        The fit. The explained fraction of hypothesis k is
        1 - max(E_k - E_noise, 0) / max(E_0 - E_noise, tiny), with E_k the energy it leaves,
        E_0 the energy the bounded nuisance alone leaves and E_noise = W C the stated noise's
        expected energy (noise is not counted against a hypothesis).
    """
    target = z.reshape(-1)
    rows, channels = z.shape
    m = nuisance.shape[-1]
    nus = nuisance.reshape(rows * channels, m)
    if isinstance(bound, tuple):
        lo, hi = bound
    else:
        lo, hi = np.full(m, -bound), np.full(m, bound)
    theta0, e0 = _bounded_fit(nus, target, lo, hi)
    left0 = (target - nus @ theta0).reshape(rows, channels)
    noise = float(rows * channels)
    parameters, explained = np.empty(len(hypotheses)), np.empty(len(hypotheses))
    leftover = np.empty(len(hypotheses))
    denominator = max(e0 - noise, 1e-12 * noise)
    for k, (hyp, direction) in enumerate(zip(hypotheses, directions, strict=True)):
        keep = [i for i in range(m) if i != hyp.valve]  # a gain loss replaces its gain
        columns = np.column_stack([direction.reshape(-1), nus[:, keep]])
        theta, energy = _bounded_fit(columns, target, np.r_[hyp.lower, lo[keep]],
                                     np.r_[hyp.upper, hi[keep]])
        parameters[k] = theta[0]
        explained[k] = 1.0 - max(energy - noise, 0.0) / denominator
        leftover[k] = max(energy - noise, 0.0) / noise
    return WindowFit(parameters, explained, leftover, np.mean(left0**2, axis=0))


HypothesisFactory = Callable[[Pipeline], list[Hypothesis]]
FACTORIES: tuple[HypothesisFactory, ...] = (plant_hypotheses, sensor_hypotheses)

__all__ = ["FACTORIES", "Hypothesis", "Pipeline", "WindowFit", "fit_window", "gain_nuisance",
           "model_nuisance", "nuisance_bounds",
           "plant_hypotheses", "sensor_hypotheses"]
