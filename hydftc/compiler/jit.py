"""How hydftc's numba kernels are compiled: the decorators the rest of the package uses.

`per_sample` is for the steps the loop runs once per controller sample (the law and its
estimators, the integration of a sample, the checks and the recording). Each is compiled once
and called; the loops receive their NamedTuples by reference (`hydftc.compiler.references`), so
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

`kernel` (and `kernel_inline`, inlined into its callers) is for compiled functions Python also
calls: the generic tree passes, the actuator geometry, solvers, one-off set-ups; they keep
reference counting. `allocating` is for a kernel that allocates and is called from the loop: its
explicit reference counting keeps the caller's `_nrt=False` from passing down to it.

`per_sample`, `per_sample_inline` and `loop` compile without reference counting (`_nrt=False`):
these kernels allocate nothing, and the reference-count pairs numba emits for every array of a
NamedTuple were ~80 % of the plant derivative's time before (4.0 -> 0.7 us at n = 2). Anything
that would allocate fails to compile ("NRT required but not enabled") instead of slowing the
loop down.

numba's disk cache of these functions is keyed on the whole package (`hydftc.compiler.locator`).
"""

from __future__ import annotations

import numba as nb

from hydftc.compiler.locator import install_locator

install_locator()

# `_nrt` is a private option of numba's, which its type hints do not list (hence the ignores).
per_sample = nb.njit(cache=True, _nrt=False)  # type: ignore[call-overload]
per_sample_inline = nb.njit(cache=True, _nrt=False, inline="always")  # type: ignore[call-overload]
per_sample_scalar = nb.njit(cache=True, inline="always")
loop = nb.njit(cache=True, _nrt=False)  # type: ignore[call-overload]
kernel = nb.njit(cache=True)
kernel_inline = nb.njit(cache=True, inline="always")
allocating = nb.njit(cache=True, _nrt=True)  # type: ignore[call-overload]
