"""NamedTuples handed to compiled code by handle: one pointer instead of every field.

numba passes a NamedTuple by value: an aggregate of every field (an array is 7 or 9 machine
words), copied into every inlined call and loaded whole at every attribute access. The closed
loop's arguments hold about 2100 such words, and the cost of compiling it grows with their size
times their uses (docs/assumptions.md A65, A80). `by_handle(value)` writes the tuple once into
a buffer in the layout compiled code uses and hands compiled code a pointer to it
(`HandleType`, one word): an attribute access is an address computation, and only the field
read is loaded. Compiled code reads a handle exactly as it reads the tuple (`plant.actuators.
u_min[i]`): nested NamedTuples are handles too, arrays and numbers are loaded as themselves.

A handle is read-only, as the tuple is: its arrays' *contents* are shared with the tuple's
arrays (writes in compiled code are seen from Python), their shapes and addresses and the
numbers are copied into the buffer once, by Python (no compilation per tuple type). The
`Handle` object keeps the tuple, and with it the arrays the buffer points into, alive. The
arrays' owner fields are null in the buffer, so compiled code with reference counting treats
them as borrowed views.
"""

from __future__ import annotations

import functools
import struct
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np
from numba import config, typeof, types
from numba.core import cgutils
from numba.core.imputils import impl_ret_borrowed, lower_getattr_generic
from numba.core.registry import cpu_target
from numba.core.typing.templates import AttributeTemplate, infer_getattr
from numba.extending import NativeValue, models, register_model, typeof_impl, unbox

from hydftc.core.errors import CompiledCodeError


class HandleType(types.Type):
    """numba type of a `Handle`: a pointer to a NamedTuple of type `tuple_type` in memory."""

    def __init__(self, tuple_type: Any) -> None:  # a numba BaseNamedTuple
        self.tuple_type = tuple_type
        super().__init__(name=f"Handle({tuple_type})")

    @property
    def key(self) -> Any:
        """Two handles are of one type when their tuples are."""
        return self.tuple_type

    def __hash__(self) -> int:
        """The hash of the name, which Python caches with the string.

        numba's dispatcher hashes an argument's type at every call from Python; its default,
        the hash of `key`, walks the whole nested tuple type (about 140 types for the loop's
        truth: ~100 us per call). Equal keys give equal names, so equal handles hash alike.
        """
        return hash(self.name)


@register_model(HandleType)
class _HandleModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type: HandleType) -> None:
        tuple_data = dmm.lookup(fe_type.tuple_type).get_data_type()
        super().__init__(dmm, fe_type, tuple_data.as_pointer())


def _field_type(tuple_type: Any, attr: str) -> Any:
    """What compiled code sees for field `attr`: a handle for a NamedTuple, else the field."""
    if attr not in tuple_type.fields:
        return None
    field = tuple_type.types[tuple_type.fields.index(attr)]
    return HandleType(field) if isinstance(field, types.BaseNamedTuple) else field


@infer_getattr
class _HandleAttributes(AttributeTemplate):
    key = HandleType

    def generic_resolve(self, typ, attr):  # type: ignore[override]
        return _field_type(typ.tuple_type, attr)


@lower_getattr_generic(HandleType)
def _get_field(context, builder, typ: Any, value, attr: str):
    """The field's address; loaded (marked invariant: the buffer never changes) unless a tuple."""
    index = typ.tuple_type.fields.index(attr)
    address = cgutils.gep_inbounds(builder, value, 0, index)
    field = typ.tuple_type.types[index]
    if isinstance(field, types.BaseNamedTuple):
        return address
    data = builder.load(address)
    data.set_metadata("invariant.load", builder.module.add_metadata([]))
    loaded = context.data_model_manager[field].from_data(builder, data)
    return impl_ret_borrowed(context, builder, field, loaded)


# numba's data layout of what a NamedTuple may hold: an array is the words (meminfo, parent,
# nitems, itemsize, data, *shape, *strides); numbers are their own size; aggregates follow the
# C rules (each member at a multiple of its alignment). `by_handle` checks the total against
# numba's own size of the tuple.
_WORD = 8  # [bytes] pointers and intp on the 64-bit targets numba supports


def _bytes(kind: Any) -> int:
    """Size of a numba integer or float type [bytes]."""
    return int(getattr(kind, "bitwidth")) // 8


def _items(kind: Any) -> tuple:
    """Member types of a numba tuple type, in order."""
    return tuple(getattr(kind, "types"))


def _size_and_alignment(kind: Any) -> tuple[int, int]:
    """Bytes and alignment of `kind` in numba's data layout."""
    if isinstance(kind, types.Array):
        return _WORD * (5 + 2 * kind.ndim), _WORD
    if isinstance(kind, types.Boolean):
        return 1, 1
    if isinstance(kind, types.Integer | types.Float):
        return _bytes(kind), _bytes(kind)
    if isinstance(kind, types.BaseTuple):
        offset, alignment = 0, 1
        for item in _items(kind):
            size, align = _size_and_alignment(item)
            offset = -(-offset // align) * align + size
            alignment = max(alignment, align)
        return -(-offset // alignment) * alignment, alignment
    raise CompiledCodeError(
        f"by_handle cannot pass a field of numba type {kind}: arrays, numbers, booleans and "
        "tuples of them are allowed"
    )


@functools.lru_cache(maxsize=256)
def _sizes(kind: Any) -> tuple[int, int]:
    """Bytes of `kind` in this module's layout and in numba's (asked once per type: 1 ms)."""
    context = cpu_target.target_context
    return _size_and_alignment(kind)[0], context.get_abi_sizeof(context.get_data_type(kind))


def _pack(kind: Any, value: Any, buffer: memoryview, offset: int) -> None:
    """Write `value` of numba type `kind` into `buffer` at byte `offset` (see `_WORD`)."""
    if isinstance(kind, types.Array):
        words = (0, 0, value.size, value.itemsize, value.ctypes.data, *value.shape,
                 *value.strides)
        struct.pack_into(f"<{len(words)}q", buffer, offset, *words)
    elif isinstance(kind, types.Boolean):
        struct.pack_into("<?", buffer, offset, bool(value))
    elif isinstance(kind, types.Integer):
        struct.pack_into(f"<{'q' if _bytes(kind) == 8 else 'i'}", buffer, offset, int(value))
    elif isinstance(kind, types.Float):
        struct.pack_into(f"<{'d' if _bytes(kind) == 8 else 'f'}", buffer, offset, float(value))
    else:  # a tuple, as _size_and_alignment lays it out
        for item_kind, item in zip(_items(kind), value, strict=True):
            size, align = _size_and_alignment(item_kind)
            offset = -(-offset // align) * align
            _pack(item_kind, item, buffer, offset)
            offset += size


@dataclass(frozen=True, slots=True)
class Handle:
    """A NamedTuple as compiled code receives it from `by_handle`.

    Attributes:
        value: The tuple (kept alive: the buffer points into its arrays).
        buffer: Its fields in compiled code's layout (uint64 words).
        address: The buffer's address.
        numba_type: `HandleType` of the tuple's numba type.
    """

    value: tuple
    buffer: np.ndarray
    address: int
    numba_type: HandleType

    def __reduce__(self) -> NoReturn:
        raise CompiledCodeError(
            "a Handle holds addresses valid in this process only and cannot be pickled: "
            "pickle the tuple (Handle.value) and pass it by_handle there"
        )


def by_handle(value: tuple) -> Handle | tuple:
    """Hand NamedTuple `value` to compiled code as one pointer (see the module's notes).

    Under ``NUMBA_DISABLE_JIT=1`` (plain Python, for debugging) it returns `value` itself.

    Raises:
        CompiledCodeError: If `value` is not a NamedTuple of arrays, numbers and NamedTuples of
            them, or numba would lay it out otherwise than this module does.
    """
    if getattr(config, "DISABLE_JIT"):
        return value
    kind = typeof(value)
    if not isinstance(kind, types.BaseNamedTuple):
        raise CompiledCodeError(
            f"by_handle takes a NamedTuple of arrays and numbers, not {type(value).__name__}"
        )
    size, expected = _sizes(kind)
    if size != expected:
        raise CompiledCodeError(
            f"by_handle lays out {type(value).__name__} in {size} bytes, numba in {expected}: "
            "this numba's data layout differs from the one hydftc.compiler.handles writes"
        )
    buffer = np.zeros(-(-size // _WORD), dtype=np.uint64)  # word-aligned
    _pack(kind, value, buffer.view(np.uint8).data, 0)
    return Handle(value, buffer, buffer.ctypes.data, HandleType(kind))


@typeof_impl.register(Handle)
def _typeof_handle(value: Handle, c) -> HandleType:
    return value.numba_type


@unbox(HandleType)
def _unbox_handle(typ: HandleType, obj, c) -> NativeValue:
    address_object = c.pyapi.object_getattr_string(obj, "address")
    address = c.unbox(types.uintp, address_object)
    c.pyapi.decref(address_object)
    pointer = c.builder.inttoptr(address.value, c.context.get_value_type(typ))
    return NativeValue(pointer, is_error=address.is_error)
