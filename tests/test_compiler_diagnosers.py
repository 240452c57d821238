"""The loop's interface to compiled diagnosers (hydftc.compiler.diagnosers)."""

from typing import NamedTuple

import numba
import numpy as np
import pytest

from hydftc.compiler.diagnosers import diagnoser_step, register_diagnoser, registered_diagnoser
from hydftc.compiler.handles import by_handle
from hydftc.core.errors import CompiledCodeError
from hydftc.diagnosers.alarms import LOCATION, TIME, TYPE, empty_alarm
from hydftc.diagnosers.leakage_only import LeakageOnlyLoop, leakage_only_step


@numba.njit
def _one_sample(diagnoser, t, q, p1, p2, u, supply, switch, alarm):
    diagnoser_step(diagnoser, t, q, p1, p2, u, supply, switch, alarm)


@pytest.mark.parametrize("passed", ["tuple", "handle"])
def test_compiled_code_calls_the_registered_step_on_the_diagnosers_fields(passed):
    diagnoser = LeakageOnlyLoop(0.0, np.array([3.0, 4.0]), np.zeros(2))
    argument = by_handle(diagnoser) if passed == "handle" else diagnoser
    zeros, alarm = np.zeros(2), empty_alarm()
    _one_sample(argument, 0.5, zeros, zeros, zeros, zeros, zeros, zeros, alarm)
    assert np.isnan(alarm).all()  # no flag: no alarm
    _one_sample(argument, 0.75, zeros, zeros, zeros, zeros, zeros, np.array([0.0, 1.0]), alarm)
    assert (alarm[TIME], alarm[TYPE], alarm[LOCATION]) == (0.75, 0.0, 4.0)
    np.testing.assert_array_equal(diagnoser.raised, [0.0, 1.0])  # its state, in place


def test_a_python_call_dispatches_on_the_class_too():
    diagnoser = LeakageOnlyLoop(0.0, np.array([3.0, 4.0]), np.zeros(2))
    zeros, alarm = np.zeros(2), empty_alarm()
    diagnoser_step(diagnoser, 1.0, zeros, zeros, zeros, zeros, zeros, np.ones(2), alarm)
    assert alarm[LOCATION] == 4.0  # both rose at once: the last valve's alarm is current
    assert registered_diagnoser(diagnoser).step is leakage_only_step


def test_an_unregistered_diagnoser_names_the_registered_ones():
    class Unknown(NamedTuple):
        a: float

    zeros = np.zeros(2)
    with pytest.raises(CompiledCodeError, match=r"Unknown is not a registered diagnoser; "
                       r"registered: .*KernelDiagnoser.*LeakageOnlyLoop"):
        diagnoser_step(Unknown(1.0), 0.0, zeros, zeros, zeros, zeros, zeros, zeros, zeros)


def test_register_diagnoser_refuses_what_the_loop_cache_cannot_stamp():
    class Mine(NamedTuple):
        a: float

    @numba.njit
    def step(a, t, q, p1, p2, u, supply, switch, alarm):
        alarm[0] = a

    with pytest.raises(CompiledCodeError, match=r"register_diagnoser\(Mine\): .*step.* of module "
                       r"'.*test_compiler_diagnosers' is not a module-level function of hydftc; "
                       r"a diagnoser of your own runs by address"):
        register_diagnoser(Mine, step)
    with pytest.raises(CompiledCodeError, match="register_diagnoser takes a NamedTuple class"):
        register_diagnoser(tuple, leakage_only_step)
    assert registered_diagnoser(Mine(1.0)) is None
