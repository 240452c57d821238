"""Your own diagnoser in the compiled loop: a numba ``cfunc`` of one fixed signature.

What `hydftc.controllers.kernel.ControllerKernel` is for a control law: the compiled loop's
disk cache holds hydftc's functions only, so a diagnoser of a user's module runs by address.
Write its sample as a cfunc of `DIAGNOSER_SIGNATURE`::

    @numba.cfunc(DIAGNOSER_SIGNATURE, cache=True)
    def mine(t, n, n_v, q, p1, p2, u, supply, switch, alarm, memory):
        ...  # float64 pointers; write alarm[0 .. ALARM_SIZE - 1] (NaN: no alarm)

and return ``DiagnoserKernel(mine, memory)`` from `Diagnoser.compiled`. Arguments: t (sample
time [s]), n joints, n_v valves, q (n,) [rad], p1, p2 (n_v,) [Pa] as measured, u (n_v,) [V] as
applied (saturated), supply (n_v,) [Pa] the supply-pressure sensor at each valve (NaN: the
robot declares none), switch (n_v,) the law's detector flags (NaN: it has none), alarm
(`hydftc.diagnosers.alarms.ALARM_SIZE`,) its current alarm, to be written, and memory (its own
float64 array, updated in place). Nothing else reaches it: no state, no fault of the plant.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import types

from hydftc.compiler.cfuncs import cfunc_signature
from hydftc.compiler.diagnosers import register_diagnoser
from hydftc.compiler.jit import per_sample
from hydftc.compiler.pointers import call_diagnoser
from hydftc.core.errors import ConfigError

_POINTER = types.CPointer(types.float64)
#: diagnoser(t, n, n_v, q, p1, p2, u, supply, switch, alarm, memory).
DIAGNOSER_SIGNATURE = types.void(types.float64, types.int64, types.int64, *(_POINTER,) * 8)


class DiagnoserKernel(NamedTuple):
    """A compiled diagnoser's sample and its memory, as returned by `Diagnoser.compiled`.

    Attributes:
        step: A numba cfunc of `DIAGNOSER_SIGNATURE`.
        memory: Its parameters and state (m,), float64, C-contiguous; updated in place.
    """

    step: object
    memory: np.ndarray


class KernelDiagnoser(NamedTuple):
    """A `DiagnoserKernel` as the compiled loop runs it (registered with `register_diagnoser`).

    Attributes:
        address: The cfunc's address.
        memory: Its memory (m,).
        switch: Scratch (n_v,): the law's flags copied into a contiguous array.
    """

    address: int
    memory: np.ndarray
    switch: np.ndarray


def kernel_diagnoser(kernel: DiagnoserKernel, n_v: int, where: str) -> KernelDiagnoser:
    """The loop's form of `kernel` for a robot of n_v valves, checked.

    Raises:
        ConfigError: If step is not a cfunc of `DIAGNOSER_SIGNATURE` or memory is not a
            writeable, C-contiguous 1-D float64 array.
    """
    step, memory = kernel
    if cfunc_signature(step) != DIAGNOSER_SIGNATURE:
        found = cfunc_signature(step) or type(step).__name__
        raise ConfigError(f"{where}: DiagnoserKernel.step must be a numba cfunc of "
                          f"DIAGNOSER_SIGNATURE {DIAGNOSER_SIGNATURE}, got {found}")
    if not (isinstance(memory, np.ndarray) and memory.dtype == np.float64 and memory.ndim == 1
            and memory.flags.c_contiguous and memory.flags.writeable):
        raise ConfigError(f"{where}: DiagnoserKernel.memory must be a writeable, C-contiguous "
                          f"1-D float64 array, got {type(memory).__name__} "
                          f"{getattr(memory, 'dtype', '')} {getattr(memory, 'shape', '')}")
    return KernelDiagnoser(int(step.address), memory,  # type: ignore[attr-defined]
                           np.zeros(n_v))


@per_sample
def kernel_diagnoser_step(
    address: int, memory: np.ndarray, seen: np.ndarray, t: float, q: np.ndarray,
    p1: np.ndarray, p2: np.ndarray, u: np.ndarray, supply: np.ndarray, switch: np.ndarray,
    alarm: np.ndarray,
) -> None:
    """Call the cfunc at `address` on this sample (n from q, n_v from u)."""
    for i in range(seen.shape[0]):  # valves: the flags may be a strided view of the law's state
        seen[i] = switch[i]
    call_diagnoser(address, t, q.shape[0], u.shape[0], q, p1, p2, u, supply, seen, alarm,
                   memory)


register_diagnoser(KernelDiagnoser, kernel_diagnoser_step)
