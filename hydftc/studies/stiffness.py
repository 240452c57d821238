"""The stiffest mode of the plant and where explicit Runge-Kutta steps stop being stable.

Three views of one question, for `hydftc.studies.convergence`:

1. *Estimate* per actuator from the hydraulics alone, at a state x with the command u held:
   the hydraulic natural frequency ``omega_h = sqrt(beta (A1^2 / V1 + A2^2 / V2) / m)`` with m
   the mass the actuator sees, ``1 / (J_a M^-1 J_a^T)_ii``, and each chamber's pressure pole
   ``-beta / V_i * K_i`` with K_i = -dQ_i/dP_i the flow-pressure coefficient of the valve and
   the leakages (the linearised orifice laws);
2. *Eigenvalues* of the linearised plant: the Jacobian of the Pinocchio oracle derivative
   (`hydftc.plant.oracle_derivative`, no compilation) by central differences;
3. *Measurement*: the growth per step of a small perturbation along the stiffest eigenvector
   under RK4 steps of h on the nonlinear plant (u held); above 1 the step is unstable.

An explicit method of stability polynomial R is stable for h lambda inside |R| <= 1; along the
ray of an eigenvalue's argument that ends at `stability_radius` (RK4: 2.785 on the negative
real axis, 2.828 on the imaginary axis), so the largest stable step is radius / |lambda|.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.actuators.hydraulics import chamber_volumes, leakage_flow, valve_flows
from hydftc.model.robot import Robot, StateShapeError
from hydftc.plant.oracle import oracle_derivative
from hydftc.plant.parameters import Plant, make_workspace
from hydftc.simulation.closed_loop import oracle_rk4_step

#: Taylor coefficients of the stability polynomials R(z) = sum c_k z^k of RK4 and BS3 (the
#: third-order solution of the pair: any 4-stage order-4 / 3-stage order-3 method) [-].
STABILITY_POLYNOMIALS = {"rk4": (1.0, 1.0, 1 / 2, 1 / 6, 1 / 24), "bs3": (1.0, 1.0, 1 / 2, 1 / 6)}
#: Relative central-difference step of the Jacobian, on 1 rad, 1 rad/s and P_s scales [-].
JACOBIAN_STEP = 1e-7
#: Size of the perturbation of the stability measurement, in the same scaled norm [-].
PERTURBATION = 1e-7
#: RK4 steps over which a perturbation's growth is measured [-].
GROWTH_STEPS = 20


class ActuatorEstimate(NamedTuple):
    """Hydraulic estimates of one actuator at one state.

    Attributes:
        natural_frequency: omega_h [rad/s].
        pressure_poles: (cap, rod) chamber poles -beta K_i / V_i [1/s].
    """

    natural_frequency: float
    pressure_poles: tuple[float, float]


class StiffestMode(NamedTuple):
    """The largest eigenvalue of the linearised plant at one state.

    Attributes:
        time: Time of the state [s].
        eigenvalue: lambda with the largest modulus [1/s] (complex).
        vector: Its eigenvector in scaled units (4n,) (complex).
        estimates: The hydraulic estimates of every actuator there.
    """

    time: float
    eigenvalue: complex
    vector: np.ndarray
    estimates: tuple[ActuatorEstimate, ...]


def state_scale(params: Plant) -> np.ndarray:
    """Scale (4n,) of the state components: 1 rad (m), 1 rad/s (m/s), P_s [SI]."""
    return make_workspace(params).error_scale


def jacobian(robot: Robot, params: Plant, t: float, x: np.ndarray,
             u: np.ndarray) -> np.ndarray:
    """d(dx/dt)/dx (4n, 4n) of the oracle plant at (t, x, u), in scaled units [1/s].

    Column j is the central difference over +-JACOBIAN_STEP scale_j; scaled units (x_j /
    scale_j) leave the eigenvalues unchanged and the eigenvectors comparable.
    """
    scale = state_scale(params)  # (4n,)
    work = make_workspace(params)
    columns = []
    for j in range(x.shape[0]):
        dx = np.zeros_like(x)
        dx[j] = JACOBIAN_STEP * scale[j]
        up = oracle_derivative(robot, params, work, t, x + dx, u)
        down = oracle_derivative(robot, params, work, t, x - dx, u)
        columns.append((up - down) / (2.0 * JACOBIAN_STEP) / scale)
    return np.column_stack(columns)


def actuator_estimates(robot: Robot, params: Plant, x: np.ndarray,
                       u: np.ndarray) -> tuple[ActuatorEstimate, ...]:
    """The hydraulic natural frequency and chamber poles of every actuator at (x, u)."""
    n, act = robot.n, params.actuators
    n_v = act.kind.shape[0]
    q = x[:n]
    jac = robot.valve_jacobian(q)  # (n_v, n) [m/rad]
    inverse_mass = jac @ np.linalg.solve(robot.mass_matrix(q), jac.T)  # (n_v, n_v) [1/kg]
    lengths = np.where(act.kind == 1, q[act.joint], robot.valve_positions(q))  # (n_v,) [m]
    estimates = []
    for i in range(n_v):
        v1, v2 = chamber_volumes(lengths[i], act.mid_length[i], act.area_cap[i],
                                 act.area_rod[i], act.volume_cap[i], act.volume_rod[i])
        beta = act.bulk_modulus[i]
        stiffness = beta * (act.area_cap[i] ** 2 / v1 + act.area_rod[i] ** 2 / v2)  # [N/m]
        p1, p2 = x[2 * n + i], x[2 * n + n_v + i]
        k1, k2 = _flow_pressure_coefficients(params, i, u[i], p1, p2)
        estimates.append(ActuatorEstimate(math.sqrt(stiffness * inverse_mass[i, i]),
                                          (-beta * k1 / v1, -beta * k2 / v2)))
    return tuple(estimates)


def _flow_pressure_coefficients(params: Plant, i: int, u: float, p1: float,
                                p2: float) -> tuple[float, float]:
    """K_i = -d(net inflow of chamber i)/dP_i [m^3/(s Pa)] of valve and leakage, by differences."""
    act = params.actuators
    transition = params.orifice_transition

    def inflows(a: float, b: float) -> tuple[float, float]:
        q1, q2 = valve_flows(u, a, b, act.valve_gain[i], act.supply_pressure[i],
                             act.return_pressure[i], transition)
        leak = leakage_flow(a, b, act.leakage_nominal[i], 0.0, transition)
        return q1 - leak, leak - q2

    dp = JACOBIAN_STEP * act.supply_pressure[i]
    k1 = -(inflows(p1 + dp, p2)[0] - inflows(p1 - dp, p2)[0]) / (2.0 * dp)
    k2 = -(inflows(p1, p2 + dp)[1] - inflows(p1, p2 - dp)[1]) / (2.0 * dp)
    return k1, k2


def stiffest_mode(robot: Robot, params: Plant, t: float, x: np.ndarray,
                  u: np.ndarray) -> StiffestMode:
    """The eigenvalue of largest modulus of the linearised plant at (t, x, u), and estimates."""
    values, vectors = np.linalg.eig(jacobian(robot, params, t, x, u))
    k = int(np.argmax(np.abs(values)))
    return StiffestMode(t, complex(values[k]), vectors[:, k],
                        actuator_estimates(robot, params, x, u))


def stability_radius(method: str, angle: float) -> float:
    """|z| where the ray z = r e^(i angle) leaves the method's region |R(z)| <= 1 [-].

    Bisection on r between 0 and 4 (both regions end before |z| = 3), after a scan that finds
    the first r at which |R| exceeds 1.
    """
    coefficients = STABILITY_POLYNOMIALS[method]
    direction = complex(math.cos(angle), math.sin(angle))

    def growth(r: float) -> float:
        z = r * direction
        return abs(sum(c * z**k for k, c in enumerate(coefficients)))

    grid = np.linspace(1e-3, 4.0, 4000)
    first = next(r for r in grid if growth(r) > 1.0)
    low, high = first - grid[1] + grid[0], first
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if growth(mid) <= 1.0 else (low, mid)
    return low


def stable_step(method: str, eigenvalue: complex) -> float:
    """Largest step [s] for which h * eigenvalue stays in the method's stability region."""
    return stability_radius(method, math.atan2(eigenvalue.imag, eigenvalue.real)) / abs(eigenvalue)


def perturbation_growth(robot: Robot, params: Plant, mode: StiffestMode, x: np.ndarray,
                        u: np.ndarray, h: float) -> float:
    """Growth per RK4 step of h [s] of a perturbation along the stiffest eigenvector [-].

    The nonlinear oracle plant, u held, over GROWTH_STEPS steps from (mode.time, x) and from
    x plus PERTURBATION times the eigenvector's real part (scaled norm): (|d_N| / |d_0|)^(1/N);
    inf if the steps diverge (a non-finite state).
    """
    scale = state_scale(params)
    direction = np.real(mode.vector) if np.any(np.real(mode.vector)) else np.imag(mode.vector)
    delta = PERTURBATION * direction / np.linalg.norm(direction) * scale  # (4n,) [SI]
    base, perturbed = x.copy(), x + delta
    work = make_workspace(params)
    for k in range(GROWTH_STEPS):
        t = mode.time + k * h
        try:
            oracle_rk4_step(robot, params, work, t, base, u, h)
            oracle_rk4_step(robot, params, work, t, perturbed, u, h)
        except StateShapeError:  # a non-finite state: the steps diverged
            return math.inf
    final = np.linalg.norm((perturbed - base) / scale)
    return float((final / PERTURBATION) ** (1.0 / GROWTH_STEPS)) if np.isfinite(final) else math.inf
