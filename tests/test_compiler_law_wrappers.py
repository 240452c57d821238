"""The generated wrapper: the memory carved into named views, in order, and numba's errors."""

import ctypes

import numpy as np
import pytest

from hydftc.compiler.cfuncs import kernel_directory
from hydftc.compiler.law_wrappers import (
    Group,
    Part,
    compile_failure,
    importable,
    load_wrapper,
    source_digest,
    wrapper_body,
)

N, N_V = 2, 3  # joints, valves
GROUPS = (  # memory order: params (a (n,), m (n_v, 2), s a number), then state (c (1,), d (n,))
    Group("params", (Part("a", ("n",)), Part("m", ("n_v", 2)), Part("s")), False),
    Group("state", (Part("c"), Part("d", ("n",))), True),
)
ORDER = ("state", "params")
SIZE = N + 2 * N_V + 1 + 1 + N


def carve_step(t, q, p1, p2, u, state, params):
    """u[i] = m[i, 1] + s * p1[i] + a[0] * q[1] + t; the state counts calls and keeps q."""
    for i in range(u.shape[0]):
        u[i] = params.m[i, 1] + params.s * p1[i] + params.a[0] * q[1] + t + p2[i]
    state.c[0] += 1.0
    for j in range(q.shape[0]):
        state.d[j] = q[j] * 2.0


def _call(kernel, t, q, p1, p2, memory):
    u = np.zeros(p1.shape[0])
    pointer = ctypes.POINTER(ctypes.c_double)
    kernel.ctypes(t, q.shape[0], p1.shape[0],
                  *(a.ctypes.data_as(pointer) for a in (q, p1, p2, u, memory)))
    return u


@pytest.fixture(scope="module")
def kernel(tmp_path_factory):
    """`carve_step` wrapped, its generated file in a cache of its own (kept while tests use it)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("HYDFTC_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
        yield load_wrapper("carve_step", carve_step, GROUPS, ORDER)


def test_the_wrapper_views_each_part_at_its_offset(kernel):
    memory = np.arange(1.0, SIZE + 1.0)  # a = [1, 2], m = [[3, 4], [5, 6], [7, 8]], s = 9
    memory[-3:] = 0.0  # c, d
    q, p1, p2 = np.array([0.5, -0.25]), np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.2, 0.3])
    u = _call(kernel, 0.125, q, p1, p2, memory)
    expected = np.array([4.0, 6.0, 8.0]) + 9.0 * p1 + 1.0 * q[1] + 0.125 + p2
    np.testing.assert_array_equal(u, expected)
    np.testing.assert_array_equal(memory[-3:], [1.0, 1.0, -0.5])  # c += 1, d = 2 q
    _call(kernel, 0.0, q, p1, p2, memory)
    assert memory[-3] == 2.0  # the state is kept between calls


def test_an_importable_step_is_written_to_the_cache_named_by_its_source(kernel):
    files = list(kernel_directory().glob("hydftc_kernel_law_carve_step_*.py"))
    assert len(files) == 1
    text = files[0].read_text()
    assert f"# step: {source_digest(carve_step)}" in text
    assert "cache=True" in text and "import_module('test_compiler_law_wrappers')" in text


def test_a_step_defined_in_a_function_is_wrapped_in_memory():
    def local(t, q, p1, p2, u, state, params):
        u[0] = q[0]

    assert importable(local) is None
    assert importable(carve_step) == ("test_compiler_law_wrappers", "carve_step")
    body = wrapper_body((Group("params", (), False), Group("state", (), True)), ORDER,
                        cache=False)
    assert "cache=False" in body and "_step(t, q, p1, p2, u, state, params)" in body


def test_compile_failure_is_one_line_at_the_first_place_in_the_step_file():
    message = ('Failed in nopython mode pipeline (step: nopython frontend)\n'
               '\x1b[1mUnknown attribute \'x\' of type Params()\x1b[0m\n\n'
               f'File "elsewhere/{__file__.rsplit("/", 1)[-1]}", line 31:\n'
               'def carve_step(...):\n'
               'During: resolving callee type\n'
               f'File "{__file__}", line 40:\n'
               'File "<string>", line 29:\n')
    line = compile_failure(RuntimeError(message), carve_step)
    assert line == f"{__file__}, line 31: Unknown attribute 'x' of type Params()"
    assert "\n" not in line
