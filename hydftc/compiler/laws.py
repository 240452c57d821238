"""One closed loop for every compiled control law: the law's step chosen by its type, statically.

A compiled law is a NamedTuple registered with `register_law(cls, step, estimates)`: `step(*law,
t, q, p1, p2, u)` (the law's fields, then the sample) runs one sample (writes u in place) and
`estimates(law)` returns the views of the law's memory the loop records. The loop calls
`law_step(law, t, q, p1, p2, u)` and `law_estimates(law)`; numba resolves them when it types the
loop, from the law's NamedTuple class (passed by handle or not,
`hydftc.compiler.handles`), to a direct call of the registered functions: no function
pointer, no wrapper, and one compiled loop (one signature in numba's disk cache) per kind of
law, for every robot. A law of a new structure is a new registration, not a new loop.

The registered functions are compiled into the loop, whose disk cache is stamped with hydftc's
source only (`hydftc.compiler.locator`): a law registered from outside the package would be
loaded stale after an edit, so `register_law` takes the package's functions only. Laws of
users are called by address instead (`hydftc.controllers.kernel.ControllerKernel`, itself a
registered law).

Under ``NUMBA_DISABLE_JIT=1`` the same names dispatch in Python, on the law's class.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

from numba.extending import overload

from hydftc.compiler.dispatch import (
    PACKAGE,
    check_named_tuple,
    check_package_functions,
    install,
    numba_entry,
    python_entry,
)

__all__ = ["PACKAGE", "RegisteredLaw", "law_estimates", "law_step", "register_law", "registered"]


class RegisteredLaw(NamedTuple):
    """How the loop runs one kind of law.

    Attributes:
        step: Compiled ``step(*law, t, q, p1, p2, u)`` (the law's fields first): one sample at
            t [s] from q (n,) [rad], p1, p2 (n_v,) [Pa]; writes u (n_v,) [V].
        estimates: Compiled ``estimates(law)``: the law's `Estimates` (views of its memory).
    """

    step: Any
    estimates: Any


_LAWS: dict[type, RegisteredLaw] = {}


def register_law(cls: type, step: Any, estimates: Any) -> type:
    """Make NamedTuple class `cls` a law the compiled loop runs with `step` and `estimates`.

    Args:
        cls: The law's NamedTuple class (its fields: the law's parameters, state, scratch).
        step: A compiled function (``hydftc.compiler.jit.per_sample``) ``step(*law, t, q,
            p1, p2, u)``: the law's fields (a NamedTuple field as a handle), then the sample.
        estimates: A compiled function ``estimates(law)`` returning the recorded estimates.

    Returns:
        `cls`.

    Raises:
        CompiledCodeError: If `cls` is not a NamedTuple, or a function is not a module-level
            function of hydftc (see the module's notes).
    """
    check_named_tuple("register_law", cls)
    check_package_functions(f"register_law({cls.__name__})", (step, estimates),
                            "a law of your own runs by address "
                            "(hydftc.controllers.kernel.ControllerKernel)")
    _LAWS[cls] = RegisteredLaw(step, estimates)
    return cls


def registered(law: Any) -> RegisteredLaw | None:
    """How the loop runs `law` (an instance), or None if its class is not registered."""
    return _LAWS.get(type(law))


def law_step(law: Any, t: float, q: Any, p1: Any, p2: Any, u: Any) -> None:
    """One sample of `law` at t [s]: writes u (n_v,) [V] from q (n,) [rad], p1, p2 (n_v,) [Pa].

    That is ``step(*law, t, q, p1, p2, u)`` of the registered step: it receives the law's fields.
    """
    python_entry(_LAWS, law, "law").step(*law, t, q, p1, p2, u)


def law_estimates(law: Any) -> Any:
    """The estimates `law` declares (views of its memory), as the loop records them."""
    return python_entry(_LAWS, law, "law").estimates(law)


# numba types and lowers `law_step` as a direct call of the registered step on the law's fields
install(law_step, _LAWS, 6)


@overload(law_estimates, inline="always", jit_options={"_nrt": False})  # type: ignore[typeddict-unknown-key]
def _law_estimates(law) -> Callable | None:
    found = numba_entry(_LAWS, law)
    if found is None:
        return None
    estimates = found.estimates

    def implementation(law):
        return estimates(law)

    return implementation
