"""How hydftc's numba kernels are compiled: the decorators the rest of the package uses.

`per_sample` is for the steps the loop runs once per controller sample (the law and its
estimators, the integration of a sample, the checks and the recording). Each is compiled once
and called; the loops receive their NamedTuples by handle (`hydftc.compiler.handles`), so
a call passes a pointer per tuple, not its fields. `per_sample_inline` is for the few-line
functions on the plant-derivative and per-joint paths (the derivative and its time terms, the
fault-channel and profile lookups, the force-dynamics terms): inlined (numba IR) into their
callers, where a call would cost more than the body. Inlining the whole tree instead (every
`per_sample` function, as up to issue 15) made numba's IR inliner re-process every callee at
every call site: about 2/3 of a cold compile of the loop (docs/assumptions.md A95). Neither
changes any arithmetic: results are bit-identical either way.

`per_sample_scalar` is `per_sample` for scalar kernels that Python also calls on arrays (the
hydraulics laws in tests and notebooks: numba broadcasts them, which allocates). Their own
compilation keeps reference counting; inlined, they compile with their caller's settings.

`loop` is for the loop itself (`run_compiled`, which calls any law through
`hydftc.compiler.laws`).

`compiled` (and `compiled_inline`, inlined into its callers) is for compiled functions Python also
calls: the generic tree passes, the actuator geometry, solvers, one-off set-ups; they keep
reference counting. `allocating` is for a kernel that allocates and is called from the loop: its
explicit reference counting keeps the caller's `_nrt=False` from passing down to it.

`per_sample`, `per_sample_inline` and `loop` compile without reference counting (`_nrt=False`):
these kernels allocate nothing, and the reference-count pairs numba emits for every array of a
NamedTuple were ~80 % of the plant derivative's time before (4.0 -> 0.7 us at n = 2). Anything
that would allocate fails to compile ("NRT required but not enabled") instead of slowing the
loop down.

numba's disk cache of these functions is keyed on the whole package (`hydftc.compiler.locator`):
each decorator compiles with numba's options and gives the function hydftc's own cache,
`PackageCache`, leaving numba's global cache classes as they are.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba as nb
from numba.core.dispatcher import Dispatcher

from hydftc.compiler.locator import PackageCache
from hydftc.core.deprecation import renamed_attributes


def cached(**options: Any) -> Callable[[Callable], Any]:
    """``numba.njit(cache=True, **options)``, cached by `PackageCache`, not numba's cache."""
    compile_ = nb.njit(**options)

    def decorate(py_func: Callable) -> Any:
        dispatcher = compile_(py_func)
        if isinstance(dispatcher, Dispatcher):  # not the function itself (NUMBA_DISABLE_JIT=1)
            dispatcher._cache = PackageCache(py_func)  # type: ignore[attr-defined]
        return dispatcher

    return decorate


# `_nrt` is a private option of numba's, which numba does not document.
per_sample = cached(_nrt=False)
per_sample_inline = cached(_nrt=False, inline="always")
per_sample_scalar = cached(inline="always")
loop = cached(_nrt=False)
compiled = cached()
compiled_inline = cached(inline="always")
allocating = cached(_nrt=True)

# "kernel" is the generated plant kernel's word (hydftc/compiler/NOTES.md, "Words").
__getattr__ = renamed_attributes(__name__, {"kernel": f"{__name__}:compiled",
                                            "kernel_inline": f"{__name__}:compiled_inline"})
