"""Calls resolved from a NamedTuple's class while numba types the loop: no pointer, no wrapper.

The one compiled loop calls a law (`hydftc.compiler.laws`) and a diagnoser
(`hydftc.compiler.diagnosers`) it does not know: each is a NamedTuple whose class is
registered with a compiled step. `install(function, table, arity)` makes the plain Python
`function(kind, *rest)` a global that numba types and lowers as a direct call of
``table[class].step(*kind, *rest)``, the tuple's fields first (a nested NamedTuple as a
handle, as any attribute access), exactly as numba lowers a call of a dispatcher; in Python
(``NUMBA_DISABLE_JIT=1``, or a call from Python) `call` does the same by dictionary.

Not an ``overload``: numba compiles an overload's body on its own to type it, and that body,
linking the whole law, cost ~2 s of a cold start (hydftc/compiler/NOTES.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from numba import types
from numba.core.imputils import lower_builtin
from numba.core.typing.templates import AbstractTemplate, infer_global, signature

from hydftc.compiler.handles import HandleType, _field_type
from hydftc.core.errors import CompiledCodeError

#: The package whose functions may be compiled into the loop (its source stamps the cache).
PACKAGE = "hydftc."


def check_package_functions(what: str, functions: tuple[Any, ...], alternative: str) -> None:
    """Refuse a function that is not a module-level function of hydftc.

    What is registered is compiled into the loop, whose disk cache is stamped with hydftc's
    source alone (`hydftc.compiler.locator`): a function of another module would be loaded
    stale after an edit of it.

    Args:
        what: How the message names the registration, e.g. "register_law(MyLaw)".
        functions: The functions (compiled or plain).
        alternative: What a user's code does instead (named in the message).

    Raises:
        CompiledCodeError: Naming the first such function and its module.
    """
    for function in functions:
        python = getattr(function, "py_func", function)
        module = getattr(python, "__module__", "") or ""
        if not module.startswith(PACKAGE) or "<locals>" in getattr(python, "__qualname__", ""):
            raise CompiledCodeError(
                f"{what}: {getattr(python, '__qualname__', python)!r} of module {module!r} is "
                f"not a module-level function of hydftc; {alternative}"
            )


def check_named_tuple(what: str, cls: Any) -> None:
    """Refuse anything but a NamedTuple class (CompiledCodeError)."""
    if not (isinstance(cls, type) and issubclass(cls, tuple) and hasattr(cls, "_fields")):
        raise CompiledCodeError(f"{what} takes a NamedTuple class, not {cls!r}")


def numba_entry(table: Mapping[type, Any], kind: Any) -> Any:
    """The registration of a numba type (a handle to a NamedTuple, or the tuple), or None."""
    kind = kind.tuple_type if isinstance(kind, HandleType) else kind
    if not isinstance(kind, types.BaseNamedTuple):
        return None
    return table.get(getattr(kind, "instance_class"))  # absent from numba's type hints


def python_entry(table: Mapping[type, Any], value: Any, what: str) -> Any:
    """The registration of `value`'s class (CompiledCodeError listing the registered ones)."""
    found = table.get(type(value))
    if found is None:
        raise CompiledCodeError(
            f"{type(value).__name__} is not a registered {what}; registered: "
            f"{', '.join(sorted(c.__name__ for c in table)) or 'none'}"
        )
    return found


def _fields(kind: Any) -> tuple[tuple[str, ...], tuple[Any, ...]]:
    """Names and numba types of the tuple's fields as the step receives them."""
    tuple_type = kind.tuple_type if isinstance(kind, HandleType) else kind
    names = tuple(tuple_type.fields)
    if isinstance(kind, HandleType):
        return names, tuple(_field_type(tuple_type, name) for name in names)
    return names, tuple(tuple_type.types)


def install(function: Callable, table: Mapping[type, Any], arity: int) -> None:
    """Make numba type and lower ``function(kind, *rest)`` as ``table[kind].step(*kind, *rest)``.

    Args:
        function: The plain Python global the loop calls (its body serves Python callers).
        table: NamedTuple class -> registration with a compiled ``step`` attribute.
        arity: Number of arguments of `function`, the tuple included.
    """

    class _Typing(AbstractTemplate):
        def generic(self, args, kws):
            if kws or len(args) != arity:
                return None
            found = numba_entry(table, args[0])
            if found is None:
                return None
            step = self.context.resolve_function_type(
                types.Dispatcher(found.step), (*_fields(args[0])[1], *args[1:]), {})
            return None if step is None else signature(step.return_type, *args)

    infer_global(function)(_Typing)

    def _lower(context, builder, sig, args):
        kind, value = sig.args[0], args[0]
        names, kinds = _fields(kind)
        if isinstance(kind, HandleType):
            values = [context.get_getattr(kind, name)(context, builder, kind, value, name)
                      for name in names]
        else:
            values = [builder.extract_value(value, i) for i in range(len(names))]
        dispatcher = types.Dispatcher(numba_entry(table, kind).step)
        step = dispatcher.get_call_type(context.typing_context, (*kinds, *sig.args[1:]), {})
        return context.get_function(dispatcher, step)(builder, (*values, *args[1:]))

    lower_builtin(function, types.VarArg(types.Any))(_lower)
