"""What a compiled controller declares: its parameters, its state and the estimates it records.

A compiled law keeps everything in one flat float64 array, its memory. A `Layout` names the
parts of that memory, each a `Field` whose shape is sized from the robot's n joints and n_v
valves (``("n_v",)``, ``("n", 3)``, ``(2,)``), parameters first, then state, in declaration
order; and it says which state fields are the law's `Estimates`, recorded by the loop beside
the truth (the others are NaN). The loop never needs to know more: it calls the law through its
address with the measurements and the memory (a `hydftc.controllers.kernel.KernelLaw` in
`hydftc.simulation.closed_loop.run_compiled`) and records the declared estimates, which are
views into the memory.

Example, a PI law with one integral state per valve::

    LAYOUT = Layout(
        params=(Field("kp", ("n",)), Field("ki", ("n",)), Field("period", ())),
        state=(Field("integral", ("n_v",)),),
        estimates={"matched": "integral"},
    )
    memory = LAYOUT.allocate(n, n_v, kp=40.0, ki=2.0, period=1e-3)
    LAYOUT.view(memory, "integral", n, n_v)  # (n_v,) view into memory

The built-in backstepping law is the other kind of compiled controller: its parameters and state
are NamedTuples (`hydftc.controllers.backstepping`) and it declares its estimates as views of its
state (`BacksteppingLaw`). Both are laws registered with `hydftc.compiler.laws`, through which
the one compiled loop calls them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from hydftc.controllers.base import Estimates
from hydftc.core.errors import ConfigError

#: The sizes a field's shape may name: joints and valves.
SIZES = ("n", "n_v")
#: How many values of each estimate the record holds: per joint or per valve.
RECORDED_SIZES = {"mismatched": "n", "matched": "n_v", "leakage": "n_v", "switch": "n_v"}


class Field(NamedTuple):
    """One named array of a compiled law's memory.

    Attributes:
        name: The field's name (a Python identifier).
        shape: Its shape, each entry an int or one of `SIZES` ("n" joints, "n_v" valves);
            () is a scalar (stored as one element).
    """

    name: str
    shape: tuple[int | str, ...] = ()

    def sized(self, n: int, n_v: int) -> tuple[int, ...]:
        """The shape for n joints and n_v valves."""
        sizes = {"n": n, "n_v": n_v}
        return tuple(sizes[d] if isinstance(d, str) else int(d) for d in self.shape)

    def size(self, n: int, n_v: int) -> int:
        """Number of elements for n joints and n_v valves [-] (1 for a scalar)."""
        return math.prod(self.sized(n, n_v))


@dataclass(frozen=True)
class Layout:
    """The declared memory of a compiled law: parameters, then state, then nothing else.

    Attributes:
        params: Fields fixed for a run (gains, periods, set points).
        state: Fields the law updates every sample.
        estimates: `Estimates` field -> name of a state field of shape ("n",) or ("n_v",), the
            law's estimate of that quantity; those not named are recorded as NaN.

    Raises:
        ConfigError: If a name repeats or is not an identifier, a shape names a size other than
            `SIZES`, or an estimate is not an `Estimates` field or not a 1-D state field.
    """

    params: tuple[Field, ...] = ()
    state: tuple[Field, ...] = ()
    estimates: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Check the declaration (see the class's Raises) and freeze `estimates`."""
        names = [f.name for f in self.fields]
        for f in self.fields:
            if not f.name.isidentifier() or names.count(f.name) > 1:
                raise ConfigError(f"Layout field {f.name!r} must be a unique identifier")
            for d in f.shape:
                if isinstance(d, str) and d not in SIZES:
                    raise ConfigError(f"Layout field {f.name!r}: shape entry {d!r} is not one "
                                      f"of {', '.join(SIZES)} or an int")
        state = {f.name: f for f in self.state}
        for quantity, name in self.estimates.items():
            if quantity not in Estimates._fields:
                raise ConfigError(f"Layout estimate {quantity!r} is not one of "
                                  f"{', '.join(Estimates._fields)}")
            shape = state[name].shape if name in state else ()
            if len(shape) != 1 or shape[0] not in SIZES:
                raise ConfigError(f"Layout estimate {quantity!r}: {name!r} must be a state field "
                                  "of shape ('n',) or ('n_v',)")
        object.__setattr__(self, "estimates", MappingProxyType(dict(self.estimates)))

    @property
    def fields(self) -> tuple[Field, ...]:
        """Parameters then state, in memory order."""
        return (*self.params, *self.state)

    def size(self, n: int, n_v: int) -> int:
        """Length of the memory for n joints and n_v valves [-]."""
        return sum(f.size(n, n_v) for f in self.fields)

    def offset(self, name: str, n: int, n_v: int) -> int:
        """Index of the first element of field `name` in the memory [-]."""
        start = 0
        for f in self.fields:
            if f.name == name:
                return start
            start += f.size(n, n_v)
        raise ConfigError(f"Layout has no field {name!r}; declared: "
                          f"{', '.join(f.name for f in self.fields)}")

    def view(self, memory: np.ndarray, name: str, n: int, n_v: int) -> np.ndarray:
        """Field `name` of `memory` as a view of its declared shape (writes go to `memory`)."""
        start = self.offset(name, n, n_v)  # raises on an unknown name
        f = next(f for f in self.fields if f.name == name)
        return memory[start : start + f.size(n, n_v)].reshape(f.sized(n, n_v))

    def allocate(self, n: int, n_v: int, **values) -> np.ndarray:
        """A memory for n joints and n_v valves: fields from `values` (broadcast), others 0.

        Raises:
            ConfigError: If a value names no field or does not broadcast to the field's shape.
        """
        memory = np.zeros(self.size(n, n_v))
        for name, value in values.items():
            target = self.view(memory, name, n, n_v)
            try:
                target[...] = np.broadcast_to(np.asarray(value, dtype=float), target.shape)
            except ValueError:
                raise ConfigError(f"Layout field {name!r} has shape {target.shape}; got "
                                  f"{np.shape(value)}") from None
        return memory

    def recorded(self, memory: np.ndarray, n: int, n_v: int) -> Estimates:
        """The estimates the loop records: views into `memory`, NaN arrays where undeclared.

        The record holds the mismatched estimate per joint (n,) and the others per valve
        (n_v,) (`RECORDED_SIZES`); a declared field of the other size is recorded as NaN.
        """
        arrays = {}
        for quantity in Estimates._fields:
            size = n if RECORDED_SIZES[quantity] == "n" else n_v
            name = self.estimates.get(quantity)
            view = None if name is None else self.view(memory, name, n, n_v)
            arrays[quantity] = (view if view is not None and view.shape[0] == size
                                else np.full(size, np.nan))
        return Estimates(**arrays)


#: The layout of a law that declares nothing (the memory is the law's own business).
UNDECLARED = Layout()
