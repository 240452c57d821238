"""The loop's interface to any compiled diagnoser: its step chosen by its type, statically.

A compiled diagnoser is a NamedTuple registered with `register_diagnoser(cls, step)`:
``step(*diagnoser, t, q, p1, p2, u, supply, switch, alarm)`` (the diagnoser's fields, then the
sample) reads what the law saw and applied at t [s] and writes its current alarm into `alarm`
(the row layout is the diagnosers layer's business, `hydftc.diagnosers.alarms`). The loop
calls `diagnoser_step(diagnoser, ...)` once per controller sample; numba resolves it, as
`hydftc.compiler.laws.law_step`, to a direct call of the registered step
(`hydftc.compiler.dispatch`): one compiled loop per kind of law and kind of diagnoser, for
every robot.

Only module-level functions of hydftc may be registered (the loop's disk cache is stamped
with hydftc's source); a user's diagnoser runs by address instead
(`hydftc.diagnosers.kernel.DiagnoserKernel`, itself a registered diagnoser).
"""

from __future__ import annotations

from typing import Any, NamedTuple

from hydftc.compiler.dispatch import (
    check_named_tuple,
    check_package_functions,
    install,
    python_entry,
)


class RegisteredDiagnoser(NamedTuple):
    """How the loop runs one kind of diagnoser.

    Attributes:
        step: Compiled ``step(*diagnoser, t, q, p1, p2, u, supply, switch, alarm)``: one
            sample at t [s] of q (n,) [rad], p1, p2 (n_v,) [Pa], the applied u (n_v,) [V], the
            supply-pressure sensor (n_v,) [Pa] (NaN: none) and the law's detector flags
            switch (n_v,) [0/1] (NaN: none); writes its current alarm (A,).
    """

    step: Any


_DIAGNOSERS: dict[type, RegisteredDiagnoser] = {}


def register_diagnoser(cls: type, step: Any) -> type:
    """Make NamedTuple class `cls` a diagnoser the compiled loop runs with `step`.

    Returns:
        `cls`.

    Raises:
        CompiledCodeError: If `cls` is not a NamedTuple, or `step` is not a module-level
            function of hydftc.
    """
    check_named_tuple("register_diagnoser", cls)
    check_package_functions(f"register_diagnoser({cls.__name__})", (step,),
                            "a diagnoser of your own runs by address "
                            "(hydftc.diagnosers.kernel.DiagnoserKernel)")
    _DIAGNOSERS[cls] = RegisteredDiagnoser(step)
    return cls


def registered_diagnoser(diagnoser: Any) -> RegisteredDiagnoser | None:
    """How the loop runs `diagnoser` (an instance), or None if its class is not registered."""
    return _DIAGNOSERS.get(type(diagnoser))


def diagnoser_step(
    diagnoser: Any, t: float, q: Any, p1: Any, p2: Any, u: Any, supply: Any, switch: Any,
    alarm: Any,
) -> None:
    """One sample of `diagnoser` at t [s]: ``step(*diagnoser, t, ..., alarm)`` (see module)."""
    python_entry(_DIAGNOSERS, diagnoser, "diagnoser").step(
        *diagnoser, t, q, p1, p2, u, supply, switch, alarm)


install(diagnoser_step, _DIAGNOSERS, 9)
