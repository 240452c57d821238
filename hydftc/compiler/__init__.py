"""The compiler layer: numba decorators, the package-stamped disk cache, tracing, generated kernels.

Infrastructure below the model: it imports nothing of hydftc but `hydftc.core.errors` and
`hydftc.core.atomic`, and the rest of the package knows only its decorators (`per_sample`,
`per_sample_scalar`, `loop`, `kernel`, `allocating`), `select`, the calls of
compiled kernels by address, and the interface through which the loop calls a law
(`register_law`, `law_step`, `law_estimates`). How a kernel is traced, keyed, cached and debugged:
`hydftc/compiler/NOTES.md`.
"""

# first: installs the package-stamped cache locator before anything is compiled
from hydftc.compiler.jit import (  # isort: skip
    allocating,
    kernel,
    loop,
    per_sample,
    per_sample_scalar,
)
from hydftc.compiler.branchless import select
from hydftc.compiler.cfuncs import (
    cached_kernel_files,
    cfunc_source,
    clear_kernel_cache,
    kernel_directory,
    load_kernel,
    traced_source,
)
from hydftc.compiler.laws import law_estimates, law_step, register_law
from hydftc.compiler.pointers import (
    call_from_python,
    call_kernel3,
    call_kernel5,
    call_law,
    call_law_joints,
    data_pointer,
)

__all__ = [
    "allocating",
    "cached_kernel_files",
    "call_from_python",
    "call_kernel3",
    "call_kernel5",
    "call_law",
    "call_law_joints",
    "cfunc_source",
    "clear_kernel_cache",
    "data_pointer",
    "kernel",
    "kernel_directory",
    "law_estimates",
    "law_step",
    "load_kernel",
    "loop",
    "per_sample",
    "per_sample_scalar",
    "register_law",
    "select",
    "traced_source",
]
