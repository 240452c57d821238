"""Your own controller on the compiled path: a numba ``cfunc`` of one fixed signature.

The simpler way to write one is `hydftc.controllers.law`: a plain-Python step over named state
and parameters, which hydftc wraps into a cfunc of `LAW_SIGNATURE` and runs as a
`ControllerKernel` (the form below, by hand, stays supported).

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

A kernel of `LAW_SIGNATURE` also receives n_v, the number of valves, after n: ``law(t, n, n_v, q,
p1, p2, u, memory)`` with p1, p2, u of n_v values; it runs on every robot, several valves per
joint included (`CONTROLLER_SIGNATURE` kernels run only where n_v = n). A kernel may declare its
memory with a `hydftc.controllers.interface.Layout` (``ControllerKernel(step, memory, layout)``):
named parameters and state fields sized from n and n_v, and the state fields that are its
estimates, which the loop then records (an undeclared estimate is recorded as NaN).
The memory must be as long as the kernel indexes: nothing can check that, and a write past its end
corrupts the process's memory. Its type is checked (`checked_kernel`) before any call.

Every kernel of these signatures runs in the one compiled loop (`run_compiled` in
`hydftc.simulation.closed_loop`) as a `KernelLaw`, a law registered with
`hydftc.compiler.laws` whose step calls the kernel through its address: one compiled loop for
all kernels, kept in numba's disk cache; with ``cache=True`` the kernel itself is compiled once
per machine too.
See `tests/test_controllers_kernel.py` for a complete example run on both paths.
"""

from __future__ import annotations

import ctypes
from typing import NamedTuple

import numpy as np
from numba import types
from numba.core.ccallback import CFunc

from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.compiler.laws import register_law, registered
from hydftc.compiler.pointers import call_law, call_law_joints
from hydftc.controllers.base import Estimates
from hydftc.controllers.interface import UNDECLARED, Layout
from hydftc.core.errors import ConfigError

_POINTER = types.CPointer(types.float64)
#: law(t, n, q, p1, p2, u, memory): one size n, for robots with one valve per joint.
CONTROLLER_SIGNATURE = types.void(
    types.float64, types.int64, _POINTER, _POINTER, _POINTER, _POINTER, _POINTER
)
#: law(t, n, n_v, q, p1, p2, u, memory): n joints and n_v valves, for every robot.
LAW_SIGNATURE = types.void(
    types.float64, types.int64, types.int64, _POINTER, _POINTER, _POINTER, _POINTER, _POINTER
)
SIGNATURES = (CONTROLLER_SIGNATURE, LAW_SIGNATURE)


class ControllerKernel(NamedTuple):
    """A compiled control law and its memory, as returned by `Controller.compiled()`.

    Attributes:
        step: A numba cfunc of `CONTROLLER_SIGNATURE` or `LAW_SIGNATURE`.
        memory: The kernel's state and parameters (m,), float64, C-contiguous; updated in place.
        layout: What the memory holds (`hydftc.controllers.interface.Layout`): its estimates
            are recorded; `UNDECLARED` (default): none are.
    """

    step: object
    memory: np.ndarray
    layout: Layout = UNDECLARED

    @property
    def address(self) -> int:
        """The step's address, by which the compiled loop calls it."""
        return int(self.step.address)  # type: ignore[attr-defined]

    @property
    def per_valve(self) -> bool:
        """Whether the step is of `LAW_SIGNATURE` (receives n_v; runs on every robot)."""
        return getattr(self.step, "_sig", None) == LAW_SIGNATURE


def call_kernel(
    step, memory: np.ndarray, t: float, q: np.ndarray, p1: np.ndarray, p2: np.ndarray
) -> np.ndarray:
    """Run one sample of a compiled law from Python (for `Controller.step`); returns u (n,) [V].

    Args:
        step: A numba cfunc of `CONTROLLER_SIGNATURE` or `LAW_SIGNATURE`.
        memory: Its memory array (updated in place).
        t: Sample time [s].
        q: Measured joint positions (n,) [rad].
        p1: Measured chamber-1 pressures (n_v,) [Pa].
        p2: Measured chamber-2 pressures (n_v,) [Pa].
    """
    law = checked_kernel(ControllerKernel(step, memory))
    arrays = [np.ascontiguousarray(a, dtype=float) for a in (q, p1, p2)]
    n, n_v = arrays[0].shape[0], arrays[1].shape[0]  # joints, valves
    u = np.zeros(n_v)
    pointer = ctypes.POINTER(ctypes.c_double)
    sizes = (n, n_v) if law.per_valve else (n,)
    step.ctypes(float(t), *sizes, *(a.ctypes.data_as(pointer) for a in (*arrays, u, memory)))
    return u


def checked_kernel(kernel: ControllerKernel, where: str = "ControllerKernel") -> ControllerKernel:
    """`kernel`, checked before its step is called and its memory written through raw pointers.

    Args:
        kernel: The law and its memory.
        where: How the error message names the kernel, e.g. "controller 'pd': ControllerKernel".

    Raises:
        ConfigError: If step is not a cfunc of `CONTROLLER_SIGNATURE` or `LAW_SIGNATURE`,
            layout is not a `Layout`, or memory is not a
            writeable, C-contiguous 1-D float64 array. (That memory is as long as the kernel
            indexes cannot be checked: an index past its end corrupts the process's memory.)
    """
    step, memory, layout = kernel
    # a cfunc's signature is the private `_sig`, absent from numba's type hints
    if not isinstance(step, CFunc) or step._sig not in SIGNATURES:  # type: ignore[attr-defined]
        found = getattr(step, "_sig", type(step).__name__)
        raise ConfigError(
            f"{where}.step must be a numba cfunc of CONTROLLER_SIGNATURE "
            f"{CONTROLLER_SIGNATURE} or LAW_SIGNATURE {LAW_SIGNATURE}, got {found}"
        )
    if not isinstance(layout, Layout):
        raise ConfigError(f"{where}.layout must be a hydftc.controllers.interface.Layout, got "
                          f"{type(layout).__name__}")
    if not (isinstance(memory, np.ndarray) and memory.dtype == np.float64 and memory.ndim == 1
            and memory.flags.c_contiguous and memory.flags.writeable):
        raise ConfigError(
            f"{where}.memory must be a writeable, C-contiguous 1-D float64 array, got "
            f"{type(memory).__name__} {getattr(memory, 'dtype', '')} "
            f"{getattr(memory, 'shape', '')}"
        )
    return kernel


def sized_kernel(kernel: ControllerKernel, n: int, n_v: int, where: str) -> ControllerKernel:
    """`kernel`, checked against a robot of n joints and n_v valves.

    Raises:
        ConfigError: If its step has one size n and n_v != n, or its memory is shorter than its
            layout declares.
    """
    if not kernel.per_valve and n_v != n:  # its one size n cannot be joints and valves
        raise ConfigError(
            f"{where}: a kernel of CONTROLLER_SIGNATURE runs robots with one valve per joint; "
            f"this robot has {n} joints and {n_v} valves (docs/assumptions.md A116): write it "
            "with LAW_SIGNATURE (it then receives n_v)"
        )
    needed = kernel.layout.size(n, n_v)
    if kernel.memory.shape[0] < needed:
        raise ConfigError(f"{where}: memory has {kernel.memory.shape[0]} values; its layout "
                          f"declares {needed} for {n} joints and {n_v} valves")
    return kernel


class KernelLaw(NamedTuple):
    """A `ControllerKernel` as the compiled loop runs it (a law of `hydftc.compiler.laws`).

    Attributes:
        address: The kernel's address (`ControllerKernel.address`).
        per_valve: Whether it is of `LAW_SIGNATURE` (receives n_v after n).
        memory: Its memory (m,), updated in place.
        estimates: What the loop records: views of the memory its `Layout` declares, NaN
            arrays for the others (`Layout.recorded`).
    """

    address: int
    per_valve: bool
    memory: np.ndarray
    estimates: Estimates


def kernel_law(kernel: ControllerKernel, n: int, n_v: int, where: str) -> KernelLaw:
    """The law the loop runs for `kernel` on a robot of n joints and n_v valves.

    Raises:
        ConfigError: As `sized_kernel`.
    """
    kernel = sized_kernel(kernel, n, n_v, where)
    return KernelLaw(kernel.address, kernel.per_valve, kernel.memory,
                     kernel.layout.recorded(kernel.memory, n, n_v))


@per_sample
def kernel_law_step(
    address: int, per_valve: bool, memory: np.ndarray, estimates: Estimates, t: float,
    q: np.ndarray, p1: np.ndarray, p2: np.ndarray, u: np.ndarray,
) -> None:
    """Call the kernel at `address` on this sample (n from q, n_v from u): a `KernelLaw`'s step.

    Args:
        address: The kernel's address.
        per_valve: Whether it receives n_v after n (`LAW_SIGNATURE`).
        memory: Its memory (m,), updated in place.
        estimates: The recorded estimates (unused here: the loop reads them).
        t: Sample time [s].
        q: Measured joint positions (n,) [rad].
        p1: Measured chamber-1 pressures (n_v,) [Pa].
        p2: Measured chamber-2 pressures (n_v,) [Pa].
        u: Valve voltages (n_v,) [V], written.
    """
    n, n_v = q.shape[0], u.shape[0]  # joints, valves
    if per_valve:
        call_law(address, t, n, n_v, q, p1, p2, u, memory)
    else:
        call_law_joints(address, t, n, q, p1, p2, u, memory)


@per_sample_inline
def kernel_law_estimates(law: KernelLaw) -> Estimates:
    """The estimates the kernel's layout declares (views of its memory, NaN for the others)."""
    e = law.estimates
    return Estimates(e.mismatched, e.matched, e.leakage, e.switch)


register_law(KernelLaw, kernel_law_step, kernel_law_estimates)


def compiled_law(controller: str, law) -> ControllerKernel | tuple | None:
    """`law.compiled()` of the `Controller` registered as `controller`, checked.

    Returns:
        None (the law runs on the Python loop), a checked `ControllerKernel`, or a law of the
        package registered with `hydftc.compiler.laws` (the built-in `BacksteppingLaw`).

    Raises:
        ConfigError: If it is anything else, or a `ControllerKernel` that fails `checked_kernel`.
    """
    compiled = law.compiled()
    if compiled is None:
        return None
    if isinstance(compiled, ControllerKernel):
        return checked_kernel(compiled, f"controller {controller!r}: ControllerKernel")
    if registered(compiled) is not None:
        return compiled
    raise ConfigError(
        f"controller {controller!r}: compiled() returned {type(compiled).__name__}; allowed: "
        "None, a ControllerKernel, or a law registered with hydftc.compiler.laws (the built-in "
        "law's BacksteppingLaw)"
    )
