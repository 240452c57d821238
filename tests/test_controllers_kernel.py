"""A user's compiled controller (`ControllerKernel`): same run on the compiled and Python loops."""

import numba
import numpy as np
import pytest

from hydftc.controllers import Controller, ControllerContext
from hydftc.controllers.conformance import ConformanceError, check_controller
from hydftc.controllers.kernel import CONTROLLER_SIGNATURE, ControllerKernel, call_kernel
from hydftc.controllers.registry import ControllerRegistry
from hydftc.core.errors import ConfigError
from hydftc.plant import compile_plant
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario

GAINS = (40.0, 2.0)  # proportional [V/rad], derivative [V s/rad]
SET_POINT_STEP = 0.2  # set point minus the start position [rad]


@numba.cfunc(CONTROLLER_SIGNATURE, cache=True)
def pd_step(t, n, q, p1, p2, u, memory):
    """PD regulation to a set point, velocity by backward difference.

    memory: [kp, kd, period, started, set point (n), sign of dc_i/dq_i (n), previous q (n)].
    """
    kp, kd, period = memory[0], memory[1], memory[2]
    for i in range(n):
        previous = memory[4 + 2 * n + i] if memory[3] > 0.0 else q[i]
        rate = (q[i] - previous) / period
        u[i] = memory[4 + n + i] * (kp * (memory[4 + i] - q[i]) - kd * rate)
        memory[4 + 2 * n + i] = q[i]
    memory[3] = 1.0


class PD(Controller):
    """The example of `hydftc.controllers.kernel`: one law, both paths."""

    def __init__(self, context, offset=SET_POINT_STEP):
        self.n = context.robot.n
        target = np.asarray(context.reference.offset) + offset
        direction = np.sign(np.diag(context.robot.valve_jacobian(target)))
        self.initial = np.concatenate(
            [[*GAINS, context.period, 0.0], target, direction, np.zeros(self.n)]
        )
        self.reset()

    def reset(self):
        self.memory = self.initial.copy()

    def step(self, t, q, p1, p2):
        return call_kernel(pd_step, self.memory, t, q, p1, p2)

    def compiled(self):
        return ControllerKernel(pd_step, self.memory)


class Mislabelled(PD):
    """Its step() is not its kernel: conformance must catch it."""

    def step(self, t, q, p1, p2):
        return 1.001 * super().step(t, q, p1, p2)


SHORT = {"simulation.duration": 0.2, "simulation.initial_velocity": "rest",
         "metrics.healthy_window": [0.0, 0.1],
         "metrics.faulty_window": [0.1, 0.2]}


@pytest.fixture(scope="module")
def short_scenario(paper_config_path):
    return build_scenario(load_config(paper_config_path, SHORT))


@pytest.fixture(scope="module")
def paper_context(short_scenario):
    sc = short_scenario
    settings = sc.config
    return ControllerContext(sc.robot, compile_plant(sc.model), sc.reference,
                             settings["simulation"]["controller_period"], settings["controller"])


@pytest.fixture
def registry():
    reg = ControllerRegistry()
    reg.register("pd", PD)
    reg.register("mislabelled", Mislabelled)
    reg.register("bad_memory", lambda c: _with_kernel(PD(c), pd_step, np.zeros(3, np.float32)))
    reg.register("bad_step", lambda c: _with_kernel(PD(c), lambda *a: None, np.zeros(10)))
    reg.register("wrong_signature", lambda c: _with_kernel(PD(c), _three_pointers, np.zeros(10)))
    reg.register("bare_cfunc", lambda c: _returning(PD(c), pd_step))
    reg.register("pair", lambda c: _returning(PD(c), (pd_step, np.zeros(10))))
    return reg


@numba.cfunc(numba.types.void(*[numba.types.CPointer(numba.types.float64)] * 3))
def _three_pointers(a, b, c):
    a[0] = 0.0


def _with_kernel(controller, step, memory):
    return _returning(controller, ControllerKernel(step, memory))


def _returning(controller, compiled):
    controller.compiled = lambda: compiled
    return controller


def test_compiled_and_python_loops_give_the_same_run(short_scenario, registry):
    compiled = run_closed_loop(short_scenario, "pd", "compiled", registry)
    python = run_closed_loop(short_scenario, "pd", "python", registry)
    assert (compiled.backend, python.backend) == ("compiled", "python")
    for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command"):
        np.testing.assert_array_equal(getattr(compiled.trace, field), getattr(python.trace, field))
    assert np.all(np.isnan(compiled.trace.mismatched_estimate))


def test_pd_kernel_regulates(short_scenario, registry):
    result = run_closed_loop(short_scenario, "pd", "compiled", registry)
    target = np.asarray(short_scenario.reference.offset) + SET_POINT_STEP
    start, final = result.trace.position[0], result.trace.position[-1]
    assert np.all(np.abs(start - target) > 0.99 * SET_POINT_STEP)
    assert np.all(np.abs(final - target) < 0.25 * SET_POINT_STEP), final - target


def test_kernel_controller_passes_conformance(registry, paper_context):
    check_controller("pd", paper_context, registry)


def test_conformance_catches_a_step_that_is_not_its_kernel(registry, paper_context):
    with pytest.raises(ConformanceError, match="'mislabelled': the ControllerKernel"):
        check_controller("mislabelled", paper_context, registry)


BAD_KERNELS = [
    ("bad_memory", "'bad_memory': ControllerKernel.memory must be .*float32"),
    ("bad_step", "'bad_step': ControllerKernel.step must be a numba cfunc .* got function"),
    ("wrong_signature", r"'wrong_signature': .*CONTROLLER_SIGNATURE .* got \(float64\*, "),
    ("bare_cfunc", r"'bare_cfunc': compiled\(\) returned CFunc; allowed: None, a ControllerKernel"),
    ("pair", r"'pair': compiled\(\) returned tuple; allowed"),
]


@pytest.mark.parametrize("name, pattern", BAD_KERNELS)
def test_bad_kernel_is_a_clear_error(short_scenario, registry, name, pattern):
    with pytest.raises(ConfigError, match=pattern):
        run_closed_loop(short_scenario, name, "compiled", registry)


@pytest.mark.parametrize("name, pattern", BAD_KERNELS)
def test_conformance_reports_a_bad_kernel_before_calling_it(
    registry, paper_context, name, pattern
):
    with pytest.raises(ConfigError, match=pattern):
        check_controller(name, paper_context, registry)


@pytest.mark.parametrize("memory, found", [
    (np.zeros(10, np.float32), "float32"),
    (np.zeros((10, 2))[:, 0], r"float64 \(10,\)"),
    (np.zeros(10).tolist(), "list"),
])
def test_call_kernel_checks_memory(memory, found):
    q = np.zeros(2)
    with pytest.raises(ConfigError, match=f"ControllerKernel.memory must be .*{found}"):
        call_kernel(pd_step, memory, 0.0, q, q, q)


def test_a_one_size_kernel_is_refused_on_a_robot_with_a_valve_each(registry, paper_config_path):
    """One size n cannot be both the joints (3) and the valves (4) of planar3_each.

    (A kernel of LAW_SIGNATURE receives both: tests/test_controllers_interface.py.)
    """
    from test_simulation import planar3_scenario

    scenario = planar3_scenario(paper_config_path, "planar3_each", "cylinder2a")
    with pytest.raises(ConfigError, match=r"robot 'planar3_each': a kernel of CONTROLLER_SIGNATURE "
                       r"runs robots with one valve per joint; this robot has 3 joints and 4 "
                       r"valves .*LAW_SIGNATURE"):
        run_closed_loop(scenario, "pd", "compiled", registry)
