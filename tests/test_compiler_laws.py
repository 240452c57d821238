"""The interface through which the one compiled loop calls any law (`hydftc.compiler.laws`)."""

from typing import NamedTuple

import numba
import numpy as np
import pytest

from hydftc.compiler.handles import by_handle
from hydftc.compiler.laws import law_estimates, law_step, register_law, registered
from hydftc.controllers.backstepping import (
    BacksteppingLaw,
    backstepping_estimates,
    backstepping_step,
)
from hydftc.controllers.base import Estimates
from hydftc.controllers.kernel import LAW_SIGNATURE, KernelLaw, kernel_law_step
from hydftc.core.errors import CompiledCodeError


@numba.cfunc(LAW_SIGNATURE)
def _gain(t, n, n_v, q, p1, p2, u, memory):
    for i in range(n_v):
        u[i] = memory[0] * (p1[i] - p2[i]) + q[0]
    memory[1] = t


@numba.njit
def _one_sample(law, q, p1, p2, u):
    """What the loop does with a law: step it, read its declared estimates."""
    law_step(law, 0.25, q, p1, p2, u)
    return law_estimates(law).matched[0]


def _kernel_law() -> KernelLaw:
    """A gain law on one joint and two valves; its memory [gain, last t, 0], t its estimate."""
    memory = np.array([2.0, 0.0, 0.0])
    nan = np.full(2, np.nan)
    return KernelLaw(int(_gain.address), True, memory,
                     Estimates(np.full(1, np.nan), memory[1:3], nan, nan))


def test_the_built_in_law_and_the_kernels_are_registered_laws():
    assert registered(BacksteppingLaw(None, None, None)) == (backstepping_step,
                                                             backstepping_estimates)
    assert registered(_kernel_law()).step is kernel_law_step
    assert registered((1, 2)) is None


@pytest.mark.parametrize("passed", ["tuple", "handle"])
def test_compiled_code_calls_the_registered_step_of_the_law(passed):
    law = _kernel_law()
    memory = law.memory
    q, p1, p2, u = np.array([0.5]), np.array([3.0, 5.0]), np.array([1.0, 1.0]), np.zeros(2)
    argument = by_handle(law) if passed == "handle" else law
    matched = _one_sample(argument, q, p1, p2, u)
    np.testing.assert_array_equal(u, [4.5, 8.5])  # 2 (p1 - p2) + q
    assert memory[1] == 0.25 and matched == 0.25  # the estimate is a view of the memory


def test_a_python_call_of_an_unregistered_law_names_the_registered_ones():
    u = np.zeros(2)

    class Unknown(NamedTuple):
        a: float

    with pytest.raises(CompiledCodeError, match=r"Unknown is not a registered law; registered: "
                       r".*BacksteppingLaw.*KernelLaw"):
        law_step(Unknown(1.0), 0.0, u, u, u, u)
    with pytest.raises(CompiledCodeError, match="Unknown is not a registered law"):
        law_estimates(Unknown(1.0))


def test_register_law_refuses_what_the_loop_cache_cannot_stamp():
    class Mine(NamedTuple):
        a: float

    @numba.njit
    def step(law, t, q, p1, p2, u):
        u[0] = law.a

    with pytest.raises(CompiledCodeError, match=r"register_law\(Mine\): .*step.* of module "
                       r"'.*test_compiler_laws' is not a module-level function of hydftc; a law "
                       r"of your own runs by address"):
        register_law(Mine, step, backstepping_estimates)
    with pytest.raises(CompiledCodeError, match="register_law takes a NamedTuple class"):
        register_law(tuple, backstepping_step, backstepping_estimates)
    assert registered(Mine(1.0)) is None
