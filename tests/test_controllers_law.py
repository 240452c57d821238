"""A law written once in plain Python: compiled into the loop, uncompiled on the Python loop.

The law is the README's example, examples/pd_pressure.py (a PD with pressure feedback), run on
the HyQ leg (one valve per joint) and on planar3_each (4 valves on 3 joints).
"""

import importlib
import sys

import numpy as np
import pytest
from short_scenarios import PAPER_FIG, SHORT_FIG, planar3_each_scenario

from hydftc.controllers import ControllerKernel, LawController, law
from hydftc.controllers.registry import ControllerRegistry
from hydftc.core.errors import CompiledCodeError, ConfigError
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario

SETTLE = 0.1  # [s] start-up transient excluded from the tracking bound
# [rad] max |e| after SETTLE: a PD without integral action keeps an error under the leg's
# weight and the leakage faults; measured 0.0302 (HyQ leg, two leakage faults) and 0.0056
# (planar3_each, one leakage fault). A bound of about 1.7 times the larger: a regression check.
ERROR_BOUND = 0.05
# Python and compiled runs of one law agree to round-off (numba and CPython may evaluate
# np.sin, expm1 and fused operations differently in the last bit) [relative].
ROUND_OFF = 1e-9
NAME = "pd_pressure:pd_pressure"  # the example law, by "module:attribute"


@pytest.fixture(scope="module")
def example(paper_config_path):
    """examples/pd_pressure.py, imported as `pd_pressure` (examples/ on sys.path meanwhile)."""
    sys.path.insert(0, str(paper_config_path.parent.parent / "examples"))
    try:
        yield importlib.import_module("pd_pressure")
    finally:
        sys.path.remove(str(paper_config_path.parent.parent / "examples"))


def hyq_scenario(duration=SHORT_FIG["simulation.duration"], extra=None):
    """The HyQ leg's short figure scenario (two leakage faults), every sample recorded."""
    overrides = {**SHORT_FIG, "simulation.record_period": 2e-4, **(extra or {})}
    if duration != SHORT_FIG["simulation.duration"]:
        overrides.update({"simulation.duration": duration,
                          "metrics.healthy_window": [0.0, duration / 2],
                          "metrics.faulty_window": [duration / 2, duration]})
    return build_scenario(load_config(PAPER_FIG, overrides))


@pytest.fixture(scope="module", params=["hyq_leg", "planar3_each"])
def run(request, example, paper_config_path):
    scenario = (hyq_scenario() if request.param == "hyq_leg"
                else planar3_each_scenario(paper_config_path))
    return scenario, run_closed_loop(scenario, NAME, "compiled")


def test_it_runs_in_the_compiled_loop_and_tracks(run):
    scenario, result = run
    assert result.backend == "compiled"
    settled = result.trace.error_time >= SETTLE
    worst = np.abs(result.trace.error[settled]).max()
    assert worst < ERROR_BOUND, f"max |e| after {SETTLE} s: {worst:.4g} rad"


def test_its_named_estimate_is_recorded(run, example):
    """The matched column is the law's low-passed load pressure, recomputed from the record."""
    scenario, result = run
    trace = result.trace
    load = trace.pressure_cap - trace.pressure_rod  # (samples, n_v) [Pa], no noise
    blend = -np.expm1(-scenario.config["simulation"]["controller_period"]
                      / example.DEFAULTS["filter_time"])
    expected = np.empty_like(load)
    expected[0] = load[0]
    for k in range(1, load.shape[0]):
        expected[k] = expected[k - 1] + blend * (load[k] - expected[k - 1])
    np.testing.assert_allclose(trace.matched_estimate, expected, rtol=1e-9)
    for undeclared in (trace.mismatched_estimate, trace.leakage_estimate, trace.switch):
        assert np.all(np.isnan(undeclared))


def excavator_scenario(paper_config_path, duration):
    """The excavator (its boom: two cylinders on one valve), no fault."""
    return build_scenario(load_config(paper_config_path.parent / "excavator.toml", {
        "simulation.duration": duration, "metrics.healthy_window": [0.0, duration / 2],
        "metrics.faulty_window": [duration / 2, duration], "faults": []}))


@pytest.mark.parametrize("robot", ["hyq_leg", "planar3_each", "excavator"])
def test_the_python_loop_runs_the_same_function(robot, example, paper_config_path):
    scenario = {"hyq_leg": lambda: hyq_scenario(0.02),
                "planar3_each": lambda: planar3_each_scenario(paper_config_path, duration=0.02),
                "excavator": lambda: excavator_scenario(paper_config_path, 0.05)}[robot]()
    compiled = run_closed_loop(scenario, NAME, "compiled")
    python = run_closed_loop(scenario, NAME, "python")
    assert (compiled.backend, python.backend) == ("compiled", "python")
    for field in ("position", "command", "matched_estimate"):
        a, b = getattr(compiled.trace, field), getattr(python.trace, field)
        np.testing.assert_allclose(a, b, rtol=ROUND_OFF, atol=ROUND_OFF * np.abs(b).max())


def test_params_come_from_the_config(example):
    """[controller.params] overrides the Python values: kp = 0 leaves only the damping terms."""
    scenario = hyq_scenario(0.02, {"controller.params": {"kp": [0.0, 0.0], "kd": 0.0}})
    law = run_closed_loop(scenario, NAME, "compiled")
    default = run_closed_loop(hyq_scenario(0.02), NAME, "compiled")
    assert scenario.config["controller"]["params"] == {"kp": [0.0, 0.0], "kd": 0.0}
    assert not np.allclose(law.trace.command, default.trace.command)


def _context(scenario):
    from hydftc.controllers.base import ControllerContext
    from hydftc.plant import compile_plant

    return ControllerContext(scenario.robot, compile_plant(scenario.model), scenario.reference,
                             scenario.config["simulation"]["controller_period"],
                             scenario.config["controller"])


@pytest.mark.parametrize(("params", "match"), [
    ({"kq": 1.0}, r"controller\.params\.kq: law 'step' has no parameter 'kq'; declared: kp, kd, "
                  r"kf, filter_time; did you mean 'kd'\?"),
    ({"kp": [1.0, 2.0, 3.0]}, r"controller\.params\.kp = \[1\.0, 2\.0, 3\.0\] \(shape \(3,\)\) "
                              r"does not fit law 'step'.s shape \('n',\) = \(2,\)"),
])
def test_a_parameter_of_a_wrong_name_or_shape_is_one_line(example, params, match):
    context = _context(hyq_scenario(0.02, {"controller.params": params}))
    with pytest.raises(ConfigError, match=match):
        example.pd_pressure(context)


def test_a_parameter_without_a_value_is_named(example):
    with pytest.raises(ConfigError, match=r"controller\.params\.kp: law 'step' needs a value of "
                                          r"shape \('n',\) = \(2,\)"):
        example.step(_context(hyq_scenario(0.02)))


def test_a_config_value_must_be_numbers():
    with pytest.raises(ConfigError, match=r"controller\.params\.kp = 'x' must be a finite number"):
        hyq_scenario(0.02, {"controller.params": {"kp": "x"}})


@law(params={"gain": ()})
def first_command_only(t, q, p1, p2, u, state, params):
    """Writes u[0] only: on the leg's two valves, one command short."""
    u[0] = params.gain * q[0]


def test_a_step_writing_too_few_commands_is_one_line():
    context = _context(hyq_scenario(0.02))
    with pytest.raises(ConfigError, match=r"law 'first_command_only' wrote 1 of the 2 commands u "
                                          r"on robot 'hyq_leg' \(n = 2 joints, n_v = 2 valves\)"):
        first_command_only.with_params(gain=1.0)(context)


def test_a_step_numba_cannot_compile_names_its_line():
    @law(state={"x": "n"})
    def uncompilable(t, q, p1, p2, u, state, params):
        u[:] = 0.0
        state.x[0] = len({"a": object()})  # a dict of objects: outside numba's subset

    line = uncompilable.function.__code__.co_firstlineno + 3  # counted from the decorator
    controller = uncompilable(_context(hyq_scenario(0.02)))  # the Python step runs
    with pytest.raises(CompiledCodeError, match=(
            rf"law 'uncompilable' cannot be compiled: \S*test_controllers_law\.py, line "
            rf"{line}: Untyped global name 'object'.*; --backend python runs it uncompiled$")):
        controller.compiled()


def test_the_compiled_form_is_a_kernel_of_the_law_signature(example):
    from hydftc.controllers.kernel import LAW_SIGNATURE

    controller = example.pd_pressure(_context(hyq_scenario(0.02)))
    assert isinstance(controller, LawController)
    kernel = controller.compiled()
    assert isinstance(kernel, ControllerKernel) and kernel.step._sig == LAW_SIGNATURE
    assert kernel.memory is controller.memory and kernel.per_valve


@pytest.mark.parametrize(("declare", "match"), [
    (lambda: law(state={"x": "m"}), r"law 'f': state\['x'\]: shape 'm' is not allowed"),
    (lambda: law(state={"x": "n"}, params={"x": "n"}),
     r"law 'f': Layout field 'x' must be a unique identifier"),
    (lambda: law(state={"x": ()}, estimates={"matched": "x"}),
     r"law 'f': Layout estimate 'matched': 'x' must be a state field"),
    (lambda: law(state={"x": "n"}, estimates=("x",)),
     r"law 'f': estimates = \('x',\) must map a recorded column \(mismatched, matched, "
     r"leakage, switch\) to a state name"),
])
def test_a_bad_declaration_is_one_line(declare, match):
    def f(t, q, p1, p2, u, state, params):
        pass

    with pytest.raises(ConfigError, match=match):
        declare()(f)


def test_a_step_of_other_arguments_is_refused():
    def f(t, q, u, state):
        pass

    with pytest.raises(ConfigError, match=r"law 'f': its step takes \(t, q, u, state\); allowed: "
                                          r"\(t, q, p1, p2, u, state, params\) and optionally"):
        law()(f)


def test_the_registry_imports_module_attribute_names(example):
    registry = ControllerRegistry()
    assert registry.factory(NAME) is example.pd_pressure


def test_it_passes_the_conformance_check(example):
    from hydftc.controllers.conformance import check_controller

    check_controller(NAME, _context(hyq_scenario(0.02)), ControllerRegistry())


def test_the_recipe_shows_the_example_law(example, paper_config_path):
    """docs/recipes/controller.md's code is examples/pd_pressure.py's, docstrings aside."""
    import ast

    def steps(source):
        tree = ast.parse(source)
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.Module) and ast.get_docstring(node):
                node.body = node.body[1:]  # the docstring
        return [ast.dump(n) for n in tree.body if not isinstance(n, ast.Import | ast.ImportFrom)]

    recipe = (paper_config_path.parent.parent / "docs" / "recipes" / "controller.md").read_text()
    block = recipe.split("## 2. Write the law in plain Python")[1].split("```python\n")[1]
    example_source = (paper_config_path.parent.parent / "examples" / "pd_pressure.py").read_text()
    assert steps(block.split("```")[0]) == steps(example_source)
