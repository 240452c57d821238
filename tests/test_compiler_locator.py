"""numba's disk cache of hydftc functions (`hydftc.compiler.locator`)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent

# A hydftc function called with a NamedTuple of another module: numba indexes that signature.
FOREIGN = textwrap.dedent("""
    from typing import NamedTuple
    import numpy as np
    from hydftc.scenario.reference import reference_at

    class Foreign(NamedTuple):
        offset: np.ndarray
        amplitude: np.ndarray
        omega: np.ndarray
        phase: np.ndarray
        breaks: np.ndarray
        coefficients: np.ndarray

    out = [np.zeros(1) for _ in range(3)]
    reference_at(Foreign(np.ones(1), *(np.ones((1, 1)) for _ in range(3)), np.zeros(0),
                         np.zeros((0, 6, 1))), 0.5, *out)
""")
NATIVE = textwrap.dedent("""
    import numpy as np
    from hydftc.scenario.reference import reference_at, sinusoid

    out = [np.zeros(1) for _ in range(3)]
    reference_at(sinusoid(*(np.ones(1) for _ in range(4))), 0.5, *out)
    print(out[0][0])
""")


def _python(code: str, path: list[Path], cache: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache),
           "PYTHONPATH": os.pathsep.join(str(p) for p in (REPO, *path))}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=600)


def test_an_index_naming_a_type_this_process_cannot_import_is_a_cache_miss(tmp_path):
    (tmp_path / "elsewhere").mkdir()
    module = tmp_path / "elsewhere" / "foreign_types.py"
    module.write_text(FOREIGN)
    cache = tmp_path / "cache"
    first = _python("import foreign_types", [module.parent], cache)
    assert first.returncode == 0, first.stderr
    indexes = list(cache.rglob("reference.reference_at-*.nbi"))
    assert indexes and b"foreign_types" in indexes[0].read_bytes()  # the foreign signature
    second = _python(NATIVE, [], cache)  # foreign_types cannot be imported here
    assert second.returncode == 0, second.stderr
    assert float(second.stdout) == pytest.approx(1.0 + math.sin(1.5), rel=1e-15)


def test_importing_hydftc_leaves_numbas_own_cache_classes_as_they_are():
    """hydftc's cache is its functions' own: numba's loader and locators stay numba's."""
    code = textwrap.dedent("""
        from numba.core import caching
        load_index = caching.IndexDataCacheFile._load_index
        locators = list(caching.CacheImpl._locator_classes)
        import hydftc
        from hydftc.compiler import locator
        from hydftc.plant import dynamics
        assert caching.IndexDataCacheFile._load_index is load_index
        assert caching.CacheImpl._locator_classes == locators
        assert isinstance(dynamics.plant_derivative._cache._cache_file, locator.TolerantIndex)
        print("ok")
    """)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=600, env={**os.environ, "PYTHONPATH": str(REPO)})
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def test_an_index_naming_a_deprecated_alias_loads_silently(monkeypatch):
    """A cache written before a rename unpickles through the alias, its warning not raised."""
    import warnings

    from numba.core import caching

    from hydftc.compiler.locator import TolerantIndex

    def old_index(self):
        warnings.warn("hydftc.compiler.references.ReferenceType is deprecated",
                      DeprecationWarning, stacklevel=1)
        return {"signature": "entry"}

    monkeypatch.setattr(caching.IndexDataCacheFile, "_load_index", old_index)
    index = TolerantIndex.__new__(TolerantIndex)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert index._load_index() == {"signature": "entry"}
