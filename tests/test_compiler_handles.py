"""NamedTuples passed to compiled code by handle (`hydftc.compiler.handles`)."""

from __future__ import annotations

import pickle
from typing import NamedTuple

import numba as nb
import numpy as np
import pytest
from numba import types
from numba.extending import intrinsic

from hydftc.compiler.handles import HandleType, by_handle
from hydftc.compiler.jit import compiled, loop, per_sample
from hydftc.core.errors import CompiledCodeError


class Inner(NamedTuple):
    values: np.ndarray  # (3,)
    count: int
    flag: bool
    matrix: np.ndarray  # (2, 3)


class Outer(NamedTuple):
    scale: float
    inner: Inner
    pair: tuple[np.ndarray, np.ndarray]
    last: bool


def _outer(seed: int = 0) -> Outer:
    rng = np.random.default_rng(seed)
    readonly = rng.normal(size=(2, 3))
    readonly.setflags(write=False)
    return Outer(
        scale=rng.normal(), inner=Inner(rng.normal(size=3), 7, True, readonly),
        pair=(rng.normal(size=2), rng.normal(size=4)), last=False,
    )


@per_sample
def _weighted_sum(o: Outer, out: np.ndarray) -> None:
    inner = o.inner
    total = 0.0
    for i in range(inner.values.shape[0]):
        total += o.scale * inner.values[i] + inner.matrix[1, i]
    out[0] = total + inner.count + (1.0 if inner.flag else 0.0) + (1.0 if o.last else 0.0)
    out[1] = o.pair[0][1] + o.pair[1][3]
    inner.values[0] = -1.0  # contents are shared with the tuple's arrays


@loop
def _run(o: Outer, out: np.ndarray) -> None:
    _weighted_sum(o, out)


@compiled
def _sum_with_reference_counting(o: Outer) -> float:
    return o.inner.values.sum() + o.inner.matrix.sum()  # arrays loaded in an NRT function


def test_compiled_code_reads_a_handle_as_it_reads_the_tuple():
    by_value, out_value = _outer(1), np.zeros(2)
    shared, out_shared = _outer(1), np.zeros(2)
    _run(by_value, out_value)
    _run(by_handle(shared), out_shared)
    np.testing.assert_array_equal(out_shared, out_value)
    assert shared.inner.values[0] == -1.0  # the write reached the Python array


def test_a_handle_in_code_with_reference_counting_borrows_its_arrays():
    o = _outer(2)
    expected = o.inner.values.sum() + o.inner.matrix.sum()
    handle = by_handle(o)
    for _ in range(3):  # a wrong reference count would free the arrays or crash here
        assert _sum_with_reference_counting(handle) == pytest.approx(expected, rel=1e-15)
    np.testing.assert_array_equal(o.inner.values, handle.value.inner.values)


def test_handles_to_tuples_of_one_structure_share_one_type():
    first, second = by_handle(_outer(3)), by_handle(_outer(4))
    assert first.numba_type == second.numba_type
    assert isinstance(first.numba_type, HandleType)
    other = _outer(3)._replace(last=np.int64(1))
    assert by_handle(other).numba_type != first.numba_type


@intrinsic
def _store_as_numba_does(typingctx, value, address):
    """numba's own layout of `value` written at `address` (the layout `_pack` must match)."""

    def codegen(context, builder, signature, args):
        data = context.data_model_manager[signature.args[0]].as_data(builder, args[0])
        builder.store(data, builder.inttoptr(args[1], data.type.as_pointer()))
        return context.get_dummy_value()

    return types.void(value, address), codegen


@nb.njit
def _numba_layout(value, address):
    _store_as_numba_does(value, address)


def test_the_buffer_holds_numba_s_own_layout_with_null_owners():
    o = _outer(5)
    handle = by_handle(o)
    expected = np.zeros_like(handle.buffer)
    _numba_layout(o, expected.ctypes.data)
    words = handle.buffer.copy()
    differ = np.flatnonzero(words != expected)
    # only owner words differ: numba's unboxed arrays carry a meminfo and a parent, ours null
    assert np.all(words[differ] == 0)
    assert differ.size == 2 * 4  # two owner words for each of the four arrays


def test_only_named_tuples_of_arrays_and_numbers_are_passed_by_handle():
    with pytest.raises(CompiledCodeError, match="NamedTuple of arrays and numbers, not tuple"):
        by_handle((np.zeros(2), 1.0))

    class WithText(NamedTuple):
        name: str

    with pytest.raises(CompiledCodeError, match="cannot pass a field of numba type unicode"):
        by_handle(WithText("x"))


def test_a_handle_is_not_pickled():
    with pytest.raises(CompiledCodeError, match="valid in this process only"):
        pickle.dumps(by_handle(_outer(6)))


def test_a_handle_type_hashes_its_name_and_equal_types_hash_alike():
    """numba's dispatcher hashes an argument's type at every call (docs/assumptions.md A191)."""
    from typing import NamedTuple

    class Inner(NamedTuple):
        a: np.ndarray

    class Outer(NamedTuple):
        inner: Inner
        x: float

    first, second = (HandleType(nb.typeof(Outer(Inner(np.zeros(2)), 1.0))) for _ in range(2))
    assert first == second and hash(first) == hash(second) == hash(first.name)
