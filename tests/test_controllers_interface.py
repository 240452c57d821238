"""A compiled controller of another structure is one module and one registration.

This module is that module: a PID law with a pressure-feedback term, written as a numba cfunc of
`LAW_SIGNATURE` over one flat memory whose parameters, state and estimates it declares with a
`Layout`; it is registered in a `ControllerRegistry` and run in the compiled loop on the HyQ leg
(one valve per joint) and on planar3_each (4 valves on 3 joints).
"""

import numba
import numpy as np
import pytest
from short_scenarios import PAPER_FIG, SHORT_FIG, planar3_each_scenario

from hydftc.controllers import Controller, ControllerKernel, Field, Layout
from hydftc.controllers.base import Estimates
from hydftc.controllers.kernel import LAW_SIGNATURE, call_kernel
from hydftc.controllers.registry import ControllerRegistry
from hydftc.core.errors import ConfigError
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario

KP, KI, KD = 200.0, 2000.0, 2.0  # [V/rad], [V/(rad s)], [V s/rad]
# Pressure feedback [V/Pa] on the load pressure's fast part: the damping the leg needs (without
# it, KF = 0, the HyQ run diverges within 5 ms).
KF = 5e-7
FILTER_TIME = 0.05  # [s] low-pass time constant of the load pressure the feedback keeps
SETTLE = 0.1  # [s] start-up transient excluded from the tracking bound
# [rad] max |e| after SETTLE on both robots; measured 0.0086, 0.0151 (HyQ leg, two leakage
# faults) and 0.0034, 0.0031, 0.0021 (planar3_each, one leakage fault).
ERROR_BOUND = 0.03

#: The PID's memory: scalars, per-joint, per-valve parameters, then its state.
LAYOUT = Layout(
    params=(
        Field("period"), Field("filter"),
        Field("kp", ("n",)), Field("ki", ("n",)), Field("kd", ("n",)),
        Field("offset", ("n",)), Field("amplitude", ("n",)), Field("omega", ("n",)),
        Field("phase", ("n",)),
        Field("kf", ("n_v",)), Field("joint", ("n_v",)), Field("direction", ("n_v",)),
    ),
    state=(Field("started"), Field("previous", ("n",)), Field("integral", ("n",)),
           Field("load", ("n_v",))),
    estimates={"mismatched": "integral", "matched": "load"},
)


@numba.cfunc(LAW_SIGNATURE, cache=True)
def pid_pressure_step(t, n, n_v, q, p1, p2, u, memory):
    """PID on each joint's tracking error, shared by its valves, minus KF (P_L - low-passed P_L).

    memory: `LAYOUT` (offsets written out below, in its order).
    """
    period, blend = memory[0], memory[1]
    kp, ki, kd = 2, 2 + n, 2 + 2 * n
    offset, amplitude, omega, phase = 2 + 3 * n, 2 + 4 * n, 2 + 5 * n, 2 + 6 * n
    kf, joint, direction = 2 + 7 * n, 2 + 7 * n + n_v, 2 + 7 * n + 2 * n_v
    started = 2 + 7 * n + 3 * n_v
    previous, integral, load = started + 1, started + 1 + n, started + 1 + 2 * n
    first = memory[started] == 0.0
    for j in range(n):
        if first:
            memory[previous + j] = q[j]
        angle = memory[omega + j] * t + memory[phase + j]
        qd = memory[offset + j] + memory[amplitude + j] * np.sin(angle)
        qd_dot = memory[amplitude + j] * memory[omega + j] * np.cos(angle)
        rate = (q[j] - memory[previous + j]) / period
        error = qd - q[j]
        memory[integral + j] += memory[ki + j] * error * period
        memory[previous + j] = q[j]
        u_joint = memory[kp + j] * error + memory[integral + j] + memory[kd + j] * (qd_dot - rate)
        for i in range(n_v):
            if int(memory[joint + i]) == j:
                u[i] = memory[direction + i] * u_joint
    for i in range(n_v):
        pressure = p1[i] - p2[i]
        if first:
            memory[load + i] = pressure
        u[i] -= memory[kf + i] * (pressure - memory[load + i])
        memory[load + i] += blend * (pressure - memory[load + i])
    memory[started] = 1.0


class PidPressure(Controller):
    """The PID with pressure feedback: the registered factory (a `Controller` class)."""

    def __init__(self, context):
        robot, ref = context.robot, context.reference
        self.n, self.n_v = robot.n, len(robot.valve_actuators)
        joints = [a.joint_index for a in robot.valve_actuators]
        jacobian = robot.valve_jacobian(np.asarray(ref.offset))  # (n_v, n)
        self.initial = LAYOUT.allocate(
            self.n, self.n_v, period=context.period,
            filter=-np.expm1(-context.period / FILTER_TIME), kp=KP, ki=KI, kd=KD,
            # a sinusoid's one term per joint: this kernel evaluates the paper's reference
            offset=ref.offset, amplitude=ref.amplitude[:, 0], omega=ref.omega[:, 0],
            phase=ref.phase[:, 0],
            kf=KF, joint=joints, direction=np.sign(jacobian[np.arange(self.n_v), joints]),
        )
        self.reset()

    def reset(self):
        self.memory = self.initial.copy()

    def step(self, t, q, p1, p2):
        return call_kernel(pid_pressure_step, self.memory, t, q, p1, p2)

    def estimates(self):
        return LAYOUT.recorded(self.memory, self.n, self.n_v)

    def compiled(self):
        return ControllerKernel(pid_pressure_step, self.memory, LAYOUT)


@pytest.fixture(scope="module")
def registry():
    reg = ControllerRegistry()
    reg.register("pid_pressure", PidPressure)
    return reg


def hyq_scenario():
    """The HyQ leg's short figure scenario (two leakage faults), every sample recorded."""
    return build_scenario(load_config(PAPER_FIG, {**SHORT_FIG, "simulation.record_period": 2e-4}))


@pytest.fixture(scope="module", params=["hyq_leg", "planar3_each"])
def run(request, registry, paper_config_path):
    scenario = (hyq_scenario() if request.param == "hyq_leg"
                else planar3_each_scenario(paper_config_path))
    return scenario, run_closed_loop(scenario, "pid_pressure", "compiled", registry)


def test_it_runs_in_the_compiled_loop_and_tracks(run):
    scenario, result = run
    assert result.backend == "compiled"
    assert len(result.actuator_names) == len(scenario.robot.valve_actuators)
    settled = result.trace.error_time >= SETTLE
    worst = np.abs(result.trace.error[settled]).max()
    assert worst < ERROR_BOUND, f"max |e| after {SETTLE} s: {worst:.4g} rad"


def test_its_declared_estimates_are_recorded(run):
    scenario, result = run
    n, n_v = scenario.robot.n, len(scenario.robot.valve_actuators)
    trace = result.trace
    assert trace.mismatched_estimate.shape[1] == n and trace.matched_estimate.shape[1] == n_v
    # declared: recorded, finite and moving
    for recorded in (trace.mismatched_estimate, trace.matched_estimate):
        assert np.all(np.isfinite(recorded)) and np.ptp(recorded, axis=0).min() > 0.0
    # the matched column is the law's low-passed load pressure: recompute it from the record
    # (every sample is recorded, and measured = true pressures without noise)
    load = trace.pressure_cap - trace.pressure_rod  # (samples, n_v) [Pa]
    blend = -np.expm1(-scenario.config["simulation"]["controller_period"] / FILTER_TIME)
    expected = np.empty_like(load)
    expected[0] = load[0]
    for k in range(1, load.shape[0]):
        expected[k] = expected[k - 1] + blend * (load[k] - expected[k - 1])
    np.testing.assert_allclose(trace.matched_estimate, expected, rtol=1e-9)
    # not declared: NaN
    assert np.all(np.isnan(trace.leakage_estimate)) and np.all(np.isnan(trace.switch))


def test_the_python_path_calls_the_same_law(registry, paper_config_path):
    """`step` (through `call_kernel`) and the compiled loop give one run, on n_v != n."""
    scenario = planar3_each_scenario(paper_config_path, duration=0.02)
    compiled = run_closed_loop(scenario, "pid_pressure", "compiled", registry)
    python = run_closed_loop(scenario, "pid_pressure", "python", registry)
    for field in ("position", "command", "mismatched_estimate", "matched_estimate"):
        np.testing.assert_array_equal(getattr(compiled.trace, field),
                                      getattr(python.trace, field))


def test_layout_offsets_are_the_kernels():
    """The offsets the cfunc writes out are the layout's (n = 3 joints, n_v = 4 valves)."""
    n, n_v = 3, 4
    assert LAYOUT.offset("kp", n, n_v) == 2
    assert LAYOUT.offset("kf", n, n_v) == 2 + 7 * n
    assert LAYOUT.offset("started", n, n_v) == 2 + 7 * n + 3 * n_v
    assert LAYOUT.offset("load", n, n_v) == 2 + 7 * n + 3 * n_v + 1 + 2 * n
    assert LAYOUT.size(n, n_v) == 2 + 7 * n + 3 * n_v + 1 + 2 * n + n_v


def test_layout_views_write_into_the_memory():
    memory = LAYOUT.allocate(2, 2, kp=[1.0, 2.0], period=1e-3)
    LAYOUT.view(memory, "load", 2, 2)[:] = 7.0
    assert memory[LAYOUT.offset("load", 2, 2)] == 7.0
    assert list(LAYOUT.view(memory, "kp", 2, 2)) == [1.0, 2.0]
    est = LAYOUT.recorded(memory, 2, 2)
    assert isinstance(est, Estimates) and list(est.matched) == [7.0, 7.0]
    assert np.all(np.isnan(est.switch))


@pytest.mark.parametrize("layout, pattern", [
    (lambda: Layout(state=(Field("a", ("n",)), Field("a", ("n",)))), "'a' must be a unique"),
    (lambda: Layout(state=(Field("a", ("m",)),)), r"shape entry 'm' is not one of n, n_v"),
    (lambda: Layout(state=(Field("a", ("n",)),), estimates={"bias": "a"}),
     "'bias' is not one of mismatched, matched, leakage, switch"),
    (lambda: Layout(params=(Field("a", ("n",)),), estimates={"matched": "a"}),
     r"'matched': 'a' must be a state field of shape \('n',\) or \('n_v',\)"),
])
def test_a_bad_layout_is_a_clear_error(layout, pattern):
    with pytest.raises(ConfigError, match=pattern):
        layout()


def test_a_memory_shorter_than_its_layout_is_refused(paper_config_path):
    reg = ControllerRegistry()

    class Short(PidPressure):
        def compiled(self):
            return ControllerKernel(pid_pressure_step, self.memory[:5].copy(), LAYOUT)

    reg.register("short", Short)
    declared = LAYOUT.size(3, 4)
    with pytest.raises(ConfigError, match=f"memory has 5 values; its layout declares {declared} "
                       "for 3 joints and 4 valves"):
        run_closed_loop(planar3_each_scenario(paper_config_path), "short", "compiled", reg)
