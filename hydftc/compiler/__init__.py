"""The compiler layer: numba decorators, the package-stamped disk cache, tracing, generated kernels.

Infrastructure below the model: it imports nothing of hydftc but `hydftc.core.errors` and
`hydftc.core.atomic`, and the rest of the package knows only its decorators (`per_sample`,
`per_sample_scalar`, `loop`, `compiled`, `allocating`), `select`, the calls of
compiled kernels by address, and the interface through which the loop calls a law
(`register_law`, `law_step`, `law_estimates`). How a kernel is traced, keyed, cached and debugged:
`hydftc/compiler/NOTES.md`.
"""

# first: the decorators, each giving its functions the package-stamped disk cache
from hydftc.compiler.jit import (  # isort: skip
    allocating,
    compiled,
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
from hydftc.core.deprecation import renamed_attributes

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
    "compiled",
    "data_pointer",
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

__getattr__ = renamed_attributes(__name__, {"kernel": "hydftc.compiler.jit:compiled"})  # 0.2.0
