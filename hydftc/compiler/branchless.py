"""Branch-free selection: an `if` on data written as a call the kernel tracer can record."""

from __future__ import annotations

from hydftc.compiler.jit import compiled_inline


@compiled_inline
def select(condition: bool, if_true: float, if_false: float) -> float:
    """`if_true` if `condition` else `if_false` (both already evaluated).

    Kernels that are traced into straight-line code (`hydftc.compiler.tracer`) use this instead of
    an ``if`` on a value that depends on the state or the input: the tracer records it as one
    conditional expression, where an ``if`` would have to be decided while tracing.
    """
    return if_true if condition else if_false
