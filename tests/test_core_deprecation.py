"""Every name renamed in 0.2.0 still works for one release, with a DeprecationWarning."""

import importlib
import subprocess
import sys

import numpy as np
import pytest

import hydftc
from hydftc.core.deprecation import REMOVED_IN, renamed_attributes, warn_renamed
from hydftc.simulation.runner import BACKEND_CHOICES, BACKENDS, backend_name

MODULE_RENAMES = [  # (module, old name, module of the new name, new name)
    ("hydftc", "LoadedRun", "hydftc", "RunResult"),
    ("hydftc.results.run_result", "LoadedRun", "hydftc.results.run_result", "RunResult"),
    ("hydftc.simulation", "simulate", "hydftc.simulation.runner", "run_closed_loop"),
    ("hydftc.simulation.runner", "simulate", "hydftc.simulation.runner", "run_closed_loop"),
    ("hydftc.plant", "reference_derivative", "hydftc.plant.oracle", "oracle_derivative"),
    ("hydftc.plant.reference", "reference_derivative", "hydftc.plant.oracle",
     "oracle_derivative"),
    ("hydftc.compiler.references", "by_reference", "hydftc.compiler.handles", "by_handle"),
    ("hydftc.compiler.references", "Reference", "hydftc.compiler.handles", "Handle"),
    ("hydftc.compiler.references", "ReferenceType", "hydftc.compiler.handles", "HandleType"),
    ("hydftc.compiler", "kernel", "hydftc.compiler.jit", "compiled"),
    ("hydftc.compiler.jit", "kernel", "hydftc.compiler.jit", "compiled"),
    ("hydftc.compiler.jit", "kernel_inline", "hydftc.compiler.jit", "compiled_inline"),
    ("hydftc.studies.convergence", "REFERENCE_STEP", "hydftc.studies.convergence",
     "CONVERGED_STEP"),
    ("hydftc.scenario", "SinusoidReference", "hydftc.scenario.reference", "sinusoid"),
    ("hydftc.scenario.reference", "SinusoidReference", "hydftc.scenario.reference", "sinusoid"),
]


@pytest.mark.parametrize("module, old, where, new", MODULE_RENAMES)
def test_a_renamed_module_attribute_warns_and_is_the_new_one(module, old, where, new):
    with pytest.warns(DeprecationWarning, match=rf"{module}\.{old} is deprecated .* use "
                                                rf"{where}\.{new}"):
        value = getattr(importlib.import_module(module), old)
    assert value is getattr(importlib.import_module(where), new)


def test_loaded_run_is_out_of_all_and_hydftc_simulate_is_the_run_result_one():
    assert "LoadedRun" not in hydftc.__all__ and "RunResult" in hydftc.__all__
    assert hydftc.simulate.__module__ == "hydftc.results.run_result"
    assert "simulate" not in hydftc.simulation.__all__
    with pytest.raises(AttributeError, match="has no attribute 'LoadedRunn'"):
        hydftc.LoadedRunn  # noqa: B018


def test_importing_hydftc_warns_about_nothing():
    """The package itself uses no deprecated name (a warning would point at hydftc's own line)."""
    code = ("import warnings; warnings.filterwarnings('error', '.* will be removed in hydftc', "
            "DeprecationWarning); import hydftc; "
            "from hydftc import cli, plant, simulation, studies; from hydftc.studies import "
            "convergence, calibration, stiffness; from hydftc.visualisation import replay")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr


def test_the_reference_backend_is_the_oracle_with_a_warning():
    assert BACKENDS == ("compiled", "python", "oracle")
    assert "reference" in BACKEND_CHOICES
    with pytest.warns(DeprecationWarning, match="backend 'reference' is deprecated .* use "
                                                "backend 'oracle'"):
        assert backend_name("reference") == "oracle"
    assert backend_name("oracle") == "oracle"
    with pytest.raises(hydftc.ConfigError, match="backend 'gpu' is not one of compiled, "
                                                 "python, oracle"):
        backend_name("gpu")


ROBOT_RENAMES = [  # (old, new, takes q)
    ("cylinders", "all_actuators", False),
    ("actuators", "valve_actuators", False),
    ("valves", "valve_groups", False),
    ("cylinder_lengths", "valve_positions", True),
    ("actuator_jacobian", "valve_jacobian", True),
    ("member_lengths", "all_actuator_positions", True),
    ("member_jacobian", "all_actuator_jacobian", True),
]


@pytest.mark.parametrize("old, new, takes_q", ROBOT_RENAMES)
def test_a_renamed_robot_attribute_warns_and_gives_the_new_ones_value(planar3_twin, old, new,
                                                                       takes_q):
    q = 0.5 * (planar3_twin.range_min + planar3_twin.range_max) + 0.1  # (n,) [rad]
    with pytest.warns(DeprecationWarning, match=rf"Robot\.{old} is deprecated .* use "
                                                rf"Robot\.{new}"):
        value = getattr(planar3_twin, old)
        value = value(q) if takes_q else value
    expected = getattr(planar3_twin, new)
    if takes_q:
        np.testing.assert_array_equal(value, expected(q))
    else:
        assert value == expected


def test_the_message_names_the_release_that_drops_the_old_name():
    with pytest.warns(DeprecationWarning) as caught:
        warn_renamed("old", "new", stacklevel=2)
    assert str(caught[0].message) == f"old is deprecated and will be removed in hydftc " \
                                     f"{REMOVED_IN}; use new"
    getter = renamed_attributes("some.module", {"old": "hydftc.core.deprecation:REMOVED_IN"})
    with pytest.raises(AttributeError, match="module 'some.module' has no attribute 'other'"):
        getter("other")
