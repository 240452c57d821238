"""Raw data pointers of arrays, for calls to compiled kernels through function pointers."""

from __future__ import annotations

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
