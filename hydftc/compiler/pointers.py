"""Raw data pointers of arrays, for calls to compiled kernels through function pointers.

Under ``NUMBA_DISABLE_JIT=1`` (kernels run as plain Python, for debugging) the same names call
the kernels through ctypes instead.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import numpy as np
from llvmlite import ir
from numba import config, types
from numba.extending import intrinsic

_C_POINTER = ctypes.POINTER(ctypes.c_double)


@intrinsic
def _data_pointer(typingctx, array):
    """Pointer to the first element of a C-contiguous float64 array (for kernel calls)."""
    if not _is_float_array(array):
        return None
    signature = types.CPointer(types.float64)(array)

    def codegen(context, builder, sig, args):
        return context.make_array(sig.args[0])(context, builder, args[0]).data

    return signature, codegen


def _is_float_array(value) -> bool:
    return isinstance(value, types.Array) and value.layout == "C" and value.dtype == types.float64


def _call_codegen(context, builder, sig, args):
    """Call ``void f(double *, ...)`` at the address args[0] with the arrays' data pointers."""
    pointers = [
        context.make_array(kind)(context, builder, value).data
        for kind, value in zip(sig.args[1:], args[1:], strict=True)
    ]
    function_type = ir.FunctionType(ir.VoidType(), [p.type for p in pointers])
    function = builder.inttoptr(args[0], function_type.as_pointer())
    builder.call(function, pointers)
    return context.get_dummy_value()


def _call_signature(address, arrays):
    if not isinstance(address, types.Integer) or not all(map(_is_float_array, arrays)):
        return None
    return types.void(address, *arrays)


# Call the C function ``void kernel(double *, ...)`` at an int64 `address` (a numba cfunc's
# ``.address``; the cfunc must outlive the call) on C-contiguous float64 arrays. An integer, unlike
# a first-class function object, costs nothing when a NamedTuple holding it is passed from Python
# to a compiled function (a cfunc there made each such call ~3 ms: numba's typeof slow path).


@intrinsic
def _call_kernel3(typingctx, address, a, b, c):
    """Call ``void kernel(double *a, double *b, double *c)`` at `address`."""
    signature = _call_signature(address, (a, b, c))
    return None if signature is None else (signature, _call_codegen)


@intrinsic
def _call_kernel5(typingctx, address, a, b, c, d, e):
    """Call ``void kernel(double *a, ..., double *e)`` at `address`."""
    signature = _call_signature(address, (a, b, c, d, e))
    return None if signature is None else (signature, _call_codegen)


def _law_codegen(context, builder, sig, args):
    """Call ``void law(double t, int64 n[, int64 n_v], double *...)`` at the address args[0]."""
    scalars = [a for kind, a in zip(sig.args[1:], args[1:], strict=True)
               if not isinstance(kind, types.Array)]
    pointers = [context.make_array(kind)(context, builder, value).data
                for kind, value in zip(sig.args[1:], args[1:], strict=True)
                if isinstance(kind, types.Array)]
    arguments = [*scalars, *pointers]
    function_type = ir.FunctionType(ir.VoidType(), [a.type for a in arguments])
    function = builder.inttoptr(args[0], function_type.as_pointer())
    builder.call(function, arguments)
    return context.get_dummy_value()


@intrinsic
def _call_law(typingctx, address, t, n, n_v, q, p1, p2, u, memory):
    """Call ``void law(double t, int64 n, int64 n_v, double *q, *p1, *p2, *u, *memory)``."""
    arrays = (q, p1, p2, u, memory)
    if not (isinstance(address, types.Integer) and all(map(_is_float_array, arrays))
            and isinstance(n, types.Integer) and isinstance(n_v, types.Integer)):
        return None
    return types.void(address, types.float64, types.int64, types.int64, *arrays), _law_codegen


@intrinsic
def _call_law_joints(typingctx, address, t, n, q, p1, p2, u, memory):
    """Call ``void law(double t, int64 n, double *q, *p1, *p2, *u, *memory)`` (n_v = n)."""
    arrays = (q, p1, p2, u, memory)
    if not (isinstance(address, types.Integer) and all(map(_is_float_array, arrays))
            and isinstance(n, types.Integer)):
        return None
    return types.void(address, types.float64, types.int64, *arrays), _law_codegen


@intrinsic
def _call_diagnoser(typingctx, address, t, n, n_v, q, p1, p2, u, supply, switch, alarm, memory):
    """Call a diagnoser's cfunc at `address` (`hydftc.diagnosers.kernel`).

    ``void diagnoser(double t, int64 n, int64 n_v, double *q, *p1, *p2, *u, *supply, *switch,
    *alarm, *memory)``.
    """
    arrays = (q, p1, p2, u, supply, switch, alarm, memory)
    if not (isinstance(address, types.Integer) and all(map(_is_float_array, arrays))
            and isinstance(n, types.Integer) and isinstance(n_v, types.Integer)):
        return None
    return types.void(address, types.float64, types.int64, types.int64, *arrays), _law_codegen


def _python_call_law(address: int, t: float, n: int, n_v: int, *arrays: np.ndarray) -> None:
    """`call_law` through ctypes (``NUMBA_DISABLE_JIT=1``)."""
    law = ctypes.CFUNCTYPE(None, ctypes.c_double, ctypes.c_int64, ctypes.c_int64,
                           *(_C_POINTER for _ in arrays))(address)
    law(float(t), int(n), int(n_v), *(_python_data_pointer(a) for a in arrays))


def _python_call_law_joints(address: int, t: float, n: int, *arrays: np.ndarray) -> None:
    """`call_law_joints` through ctypes (``NUMBA_DISABLE_JIT=1``)."""
    law = ctypes.CFUNCTYPE(None, ctypes.c_double, ctypes.c_int64,
                           *(_C_POINTER for _ in arrays))(address)
    law(float(t), int(n), *(_python_data_pointer(a) for a in arrays))


def call_from_python(address: int, *arrays: np.ndarray) -> None:
    """Call ``void kernel(double *, ...)`` at `address` from Python, through ctypes.

    Args:
        address: The kernel's address.
        *arrays: C-contiguous float64 arrays (outputs are written in place).
    """
    kernel = ctypes.CFUNCTYPE(None, *(_C_POINTER for _ in arrays))(address)
    kernel(*(_checked(array).ctypes.data_as(_C_POINTER) for array in arrays))


def _checked(array: np.ndarray) -> np.ndarray:
    """`array` if a kernel may write through its data pointer, else TypeError."""
    if array.dtype != np.float64 or not array.flags.c_contiguous:
        raise TypeError("kernel arguments must be C-contiguous float64 arrays")
    return array


def _python_data_pointer(array: np.ndarray) -> Any:
    """A ctypes pointer to the first element of a C-contiguous float64 array."""
    return _checked(array).ctypes.data_as(_C_POINTER)


def _python_call_kernel3(address: int, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
    """`call_from_python` with three arrays."""
    call_from_python(address, a, b, c)


def _python_call_kernel5(address: int, a: np.ndarray, b: np.ndarray, c: np.ndarray,
                         d: np.ndarray, e: np.ndarray) -> None:
    """`call_from_python` with five arrays."""
    call_from_python(address, a, b, c, d, e)


# Under NUMBA_DISABLE_JIT=1 (kernels run as plain Python) the same names call through ctypes.
# numba.config sets its options when imported, so its type hints do not list them.
_JIT_DISABLED = bool(getattr(config, "DISABLE_JIT"))
data_pointer: Callable[..., Any] = _python_data_pointer if _JIT_DISABLED else _data_pointer
call_kernel3: Callable[..., None] = _python_call_kernel3 if _JIT_DISABLED else _call_kernel3
call_kernel5: Callable[..., None] = _python_call_kernel5 if _JIT_DISABLED else _call_kernel5
# A controller's law by address: (t, n, n_v, q, p1, p2, u, memory), or (t, n, q, ...) with n_v = n.
call_law: Callable[..., None] = _python_call_law if _JIT_DISABLED else _call_law
call_law_joints: Callable[..., None] = (_python_call_law_joints if _JIT_DISABLED
                                        else _call_law_joints)
# A diagnoser by address: (t, n, n_v, q, p1, p2, u, supply, switch, alarm, memory).
call_diagnoser: Callable[..., None] = _python_call_law if _JIT_DISABLED else _call_diagnoser
