"""Raw data pointers of arrays, for calls to compiled kernels through function pointers."""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic


@intrinsic
def data_pointer(typingctx, array):
    """Pointer to the first element of a C-contiguous float64 array (for kernel calls)."""
    if not (isinstance(array, types.Array) and array.layout == "C"
            and array.dtype == types.float64):
        return None
    signature = types.CPointer(types.float64)(array)

    def codegen(context, builder, sig, args):
        return context.make_array(sig.args[0])(context, builder, args[0]).data

    return signature, codegen


@intrinsic
def call_kernel(typingctx, address, q, v, out):
    """Call the C function ``void kernel(double *q, double *v, double *out)`` at `address`.

    `address` is an int64 (a numba cfunc's ``.address``; the cfunc must outlive the call) and q,
    v, out C-contiguous float64 arrays. An integer, unlike a first-class function object, costs
    nothing when a NamedTuple holding it is passed from Python to a compiled function.
    """
    arrays = (q, v, out)
    if not isinstance(address, types.Integer) or not all(
        isinstance(a, types.Array) and a.layout == "C" and a.dtype == types.float64
        for a in arrays
    ):
        return None
    signature = types.void(address, q, v, out)

    def codegen(context, builder, sig, args):
        pointers = [
            context.make_array(kind)(context, builder, value).data
            for kind, value in zip(sig.args[1:], args[1:], strict=True)
        ]
        function_type = ir.FunctionType(ir.VoidType(), [p.type for p in pointers])
        function = builder.inttoptr(args[0], function_type.as_pointer())
        builder.call(function, pointers)
        return context.get_dummy_value()

    return signature, codegen
