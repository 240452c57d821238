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

from numba import types
from numba.core.imputils import lower_builtin
from numba.core.typing.templates import AbstractTemplate, infer_global, signature
from numba.extending import overload

from hydftc.compiler.handles import HandleType, _field_type
from hydftc.core.errors import CompiledCodeError

#: The package whose functions may be compiled into the loop (its source stamps the cache).
PACKAGE = "hydftc."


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
    if not (isinstance(cls, type) and issubclass(cls, tuple) and hasattr(cls, "_fields")):
        raise CompiledCodeError(f"register_law takes a NamedTuple class, not {cls!r}")
    for function in (step, estimates):
        python = getattr(function, "py_func", function)
        module = getattr(python, "__module__", "") or ""
        if not module.startswith(PACKAGE) or "<locals>" in getattr(python, "__qualname__", ""):
            raise CompiledCodeError(
                f"register_law({cls.__name__}): {getattr(python, '__qualname__', python)!r} of "
                f"module {module!r} is not a module-level function of hydftc; a law of your own "
                "runs by address (hydftc.controllers.kernel.ControllerKernel)"
            )
    _LAWS[cls] = RegisteredLaw(step, estimates)
    return cls


def registered(law: Any) -> RegisteredLaw | None:
    """How the loop runs `law` (an instance), or None if its class is not registered."""
    return _LAWS.get(type(law))


def _numba_registered(law: Any) -> RegisteredLaw | None:
    """The registration of a law's numba type (a handle to a NamedTuple, or the tuple)."""
    kind = law.tuple_type if isinstance(law, HandleType) else law
    if not isinstance(kind, types.BaseNamedTuple):
        return None
    return _LAWS.get(getattr(kind, "instance_class"))  # absent from numba's type hints


def law_step(law: Any, t: float, q: Any, p1: Any, p2: Any, u: Any) -> None:
    """One sample of `law` at t [s]: writes u (n_v,) [V] from q (n,) [rad], p1, p2 (n_v,) [Pa].

    That is ``step(*law, t, q, p1, p2, u)`` of the registered step: it receives the law's fields.
    """
    _python_registered(law).step(*law, t, q, p1, p2, u)


def law_estimates(law: Any) -> Any:
    """The estimates `law` declares (views of its memory), as the loop records them."""
    return _python_registered(law).estimates(law)


def _python_registered(law: Any) -> RegisteredLaw:
    found = registered(law)
    if found is None:
        raise CompiledCodeError(
            f"{type(law).__name__} is not a registered law; registered: "
            f"{', '.join(sorted(c.__name__ for c in _LAWS)) or 'none'}"
        )
    return found


# How numba types and lowers `law_step`: a direct call of the registered step on the law's fields
# (as numba lowers a call of a dispatcher), not an overload: numba compiles an overload's body
# on its own to type it, and that body, linking the whole law, cost ~2 s of a cold start.


def _fields(law: Any) -> tuple[tuple[str, ...], tuple[Any, ...]]:
    """Names and numba types of the law's fields as the step receives them."""
    kind = law.tuple_type if isinstance(law, HandleType) else law
    names = tuple(kind.fields)
    if isinstance(law, HandleType):
        return names, tuple(_field_type(kind, name) for name in names)
    return names, tuple(kind.types)


def _step_signature(context: Any, law: Any, rest: tuple) -> Any:
    """The registered step's signature for this law and the other arguments, or None."""
    found = _numba_registered(law)
    if found is None:
        return None
    return context.resolve_function_type(types.Dispatcher(found.step),
                                         (*_fields(law)[1], *rest), {})


@infer_global(law_step)
class _LawStepTyping(AbstractTemplate):
    def generic(self, args, kws):
        if kws or len(args) != 6:
            return None
        step = _step_signature(self.context, args[0], tuple(args[1:]))
        return None if step is None else signature(step.return_type, *args)


@lower_builtin(law_step, types.VarArg(types.Any))
def _lower_law_step(context, builder, sig, args):
    law_type, law = sig.args[0], args[0]
    names, kinds = _fields(law_type)
    if isinstance(law_type, HandleType):
        values = [context.get_getattr(law_type, name)(context, builder, law_type, law, name)
                  for name in names]
    else:
        values = [builder.extract_value(law, i) for i in range(len(names))]
    found = _numba_registered(law_type)
    assert found is not None  # typed by _LawStepTyping
    function = types.Dispatcher(found.step)
    step = function.get_call_type(context.typing_context, (*kinds, *sig.args[1:]), {})
    return context.get_function(function, step)(builder, (*values, *args[1:]))


@overload(law_estimates, inline="always", jit_options={"_nrt": False})  # type: ignore[typeddict-unknown-key]
def _law_estimates(law) -> Callable | None:
    found = _numba_registered(law)
    if found is None:
        return None
    estimates = found.estimates

    def implementation(law):
        return estimates(law)

    return implementation
