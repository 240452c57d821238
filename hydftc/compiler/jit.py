"""How hydftc's numba kernels are compiled: the decorators the rest of the package uses.

`per_sample` is for everything the loop runs once per controller sample or per plant
derivative (the law and its estimators, the RK4 step, the time terms, the checks and the
recording). Such a function is inlined (numba IR) into its caller: a call that is not inlined
passes its NamedTuple arguments (`PlantParams`, `PlantWorkspace`, `BacksteppingParams`: tens of
arrays) field by field, and the 20-odd call boundaries of a controller step cost 0.9 of its
4.9 us (measured at n = 2: real-time factor 41 -> 50, results bit-identical). Inlining changes
no arithmetic; it costs compile time once (the loop is cached on disk).

`per_sample_scalar` is `per_sample` for scalar kernels that Python also calls on arrays (the
hydraulics laws in tests and notebooks: numba broadcasts them, which allocates). Their own
compilation keeps reference counting; inlined, they compile with their caller's settings.

`loop` is for the loops themselves (`run_compiled`, `run_kernel`).

`kernel` (and `kernel_inline`, inlined into its callers) is for compiled functions Python also
calls: the generic tree passes, the actuator geometry, solvers, one-off set-ups; they keep
reference counting. `allocating` is for a kernel that allocates and is called from the loop: its
explicit reference counting keeps the caller's `_nrt=False` from passing down to it.

`per_sample` and `loop` compile without numba's reference counting (`_nrt=False`): these
kernels allocate nothing, and the reference-count pairs numba emits for every array of a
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
per_sample = nb.njit(cache=True, _nrt=False, inline="always")  # type: ignore[call-overload]
per_sample_scalar = nb.njit(cache=True, inline="always")
loop = nb.njit(cache=True, _nrt=False)  # type: ignore[call-overload]
kernel = nb.njit(cache=True)
kernel_inline = nb.njit(cache=True, inline="always")
allocating = nb.njit(cache=True, _nrt=True)  # type: ignore[call-overload]
