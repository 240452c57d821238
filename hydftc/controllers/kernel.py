"""Your own controller on the compiled path: a numba ``cfunc`` of one fixed signature.

A plain-Python `Controller` runs on the Python loop (`Controller.step` per sample, about 55 us
of Python overhead each: 59 us per step against 5 us compiled in the README's speed table). To
run inside the compiled loop instead, write the law as a numba ``cfunc`` of
`CONTROLLER_SIGNATURE` and return it, with the array it keeps its memory in, from
`Controller.compiled()` as a `ControllerKernel`::

    import numba
    from hydftc.controllers import Controller
    from hydftc.controllers.kernel import CONTROLLER_SIGNATURE, ControllerKernel, call_kernel

    @numba.cfunc(CONTROLLER_SIGNATURE, cache=True)
    def pd_step(t, n, q, p1, p2, u, memory):
        for i in range(n):               # q, p1, p2, u, memory are float64 pointers
            u[i] = -memory[0] * (q[i] - memory[1 + i])

    class PD(Controller):
        ...
        def step(self, t, q, p1, p2):                        # the Python path: same law
            return call_kernel(pd_step, self.memory, t, q, p1, p2)

        def compiled(self):
            return ControllerKernel(pd_step, self.memory)   # memory: float64 array

Arguments of the kernel: t (sample time [s]), n (joints), q (n,) [rad], p1, p2 (n,) [Pa] (the
measurements Assumption 2 allows), u (n,) [V] (to be written; the loop saturates it to the valve
limits afterwards) and memory (the kernel's own float64 array: gains, estimator states, anything
it must keep between samples; it is updated in place, so the Python object sees the final state).
The memory must be as long as the kernel indexes: nothing can check that, and a write past its end
corrupts the process's memory. Its type is checked (`checked_kernel`) before any call.

Every kernel of this signature shares one compiled loop (`run_kernel` in
`hydftc.simulation.closed_loop`), compiled once and kept in numba's disk cache; with
``cache=True`` the kernel itself is compiled once per machine too. A kernel has no estimates to
record: the record's estimate columns are NaN (as for any controller without `estimates`).
See `tests/test_controllers_kernel.py` for a complete example run on both paths.
"""

from __future__ import annotations

import ctypes
from typing import NamedTuple

import numpy as np
from numba import types
from numba.core.ccallback import CFunc

from hydftc.controllers.backstepping import BacksteppingParams
from hydftc.core.errors import ConfigError

_POINTER = types.CPointer(types.float64)
CONTROLLER_SIGNATURE = types.void(
    types.float64, types.int64, _POINTER, _POINTER, _POINTER, _POINTER, _POINTER
)


class ControllerKernel(NamedTuple):
    """A compiled control law and its memory, as returned by `Controller.compiled()`.

    Attributes:
        step: A numba cfunc of `CONTROLLER_SIGNATURE`.
        memory: The kernel's state and parameters (m,), float64, C-contiguous; updated in place.
    """

    step: object
    memory: np.ndarray


def call_kernel(
    step, memory: np.ndarray, t: float, q: np.ndarray, p1: np.ndarray, p2: np.ndarray
) -> np.ndarray:
    """Run one sample of a compiled law from Python (for `Controller.step`); returns u (n,) [V].

    Args:
        step: A numba cfunc of `CONTROLLER_SIGNATURE`.
        memory: Its memory array (updated in place).
        t: Sample time [s].
        q: Measured joint positions (n,) [rad].
        p1: Measured chamber-1 pressures (n,) [Pa].
        p2: Measured chamber-2 pressures (n,) [Pa].
    """
    checked_kernel(ControllerKernel(step, memory))
    arrays = [np.ascontiguousarray(a, dtype=float) for a in (q, p1, p2)]
    u = np.zeros(arrays[0].shape[0])
    pointer = ctypes.POINTER(ctypes.c_double)
    step.ctypes(
        float(t), u.shape[0], *(a.ctypes.data_as(pointer) for a in (*arrays, u, memory))
    )
    return u


def checked_kernel(kernel: ControllerKernel, where: str = "ControllerKernel") -> ControllerKernel:
    """`kernel`, checked before its step is called and its memory written through raw pointers.

    Args:
        kernel: The law and its memory.
        where: How the error message names the kernel, e.g. "controller 'pd': ControllerKernel".

    Raises:
        ConfigError: If step is not a cfunc of `CONTROLLER_SIGNATURE`, or memory is not a
            writeable, C-contiguous 1-D float64 array. (That memory is as long as the kernel
            indexes cannot be checked: an index past its end corrupts the process's memory.)
    """
    step, memory = kernel
    # a cfunc's signature is the private `_sig`, absent from numba's type hints
    if not isinstance(step, CFunc) or step._sig != CONTROLLER_SIGNATURE:  # type: ignore[attr-defined]
        found = getattr(step, "_sig", type(step).__name__)
        raise ConfigError(
            f"{where}.step must be a numba cfunc of CONTROLLER_SIGNATURE "
            f"{CONTROLLER_SIGNATURE}, got {found}"
        )
    if not (isinstance(memory, np.ndarray) and memory.dtype == np.float64 and memory.ndim == 1
            and memory.flags.c_contiguous and memory.flags.writeable):
        raise ConfigError(
            f"{where}.memory must be a writeable, C-contiguous 1-D float64 array, got "
            f"{type(memory).__name__} {getattr(memory, 'dtype', '')} "
            f"{getattr(memory, 'shape', '')}"
        )
    return kernel


def compiled_law(controller: str, law) -> ControllerKernel | tuple | None:
    """`law.compiled()` of the `Controller` registered as `controller`, checked.

    Returns:
        None (the law runs on the Python loop), a checked `ControllerKernel`, or the built-in
        backstepping law's (params, state, work).

    Raises:
        ConfigError: If it is anything else, or a `ControllerKernel` that fails `checked_kernel`.
    """
    compiled = law.compiled()
    if compiled is None:
        return None
    if isinstance(compiled, ControllerKernel):
        return checked_kernel(compiled, f"controller {controller!r}: ControllerKernel")
    if (isinstance(compiled, tuple) and len(compiled) == 3
            and isinstance(compiled[0], BacksteppingParams)):
        return compiled
    raise ConfigError(
        f"controller {controller!r}: compiled() returned {type(compiled).__name__}; allowed: "
        "None, a ControllerKernel, or the built-in law's (params, state, work)"
    )
