"""Branch-free selection (`hydftc.compiler.branchless.select`)."""

import numba as nb
import pytest

from hydftc.compiler.branchless import select


@pytest.mark.parametrize(("condition", "expected"), [(True, 1.5), (False, -2.0)])
def test_select_picks_by_condition(condition, expected):
    assert select(condition, 1.5, -2.0) == expected


def test_select_inlines_into_compiled_code():
    @nb.njit
    def clipped(x: float) -> float:
        return select(x > 1.0, 1.0, select(x < -1.0, -1.0, x))

    assert [clipped(x) for x in (-3.0, -0.5, 0.0, 0.75, 9.0)] == [-1.0, -0.5, 0.0, 0.75, 1.0]
