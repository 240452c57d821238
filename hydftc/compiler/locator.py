"""numba's disk cache keyed on the whole hydftc package, not on one file.

numba's disk cache keys a function on the content of its own file only, which is wrong for
code that inlines functions from other files (the loop inlines the plant, the faults, the law):
an edit there would leave a stale loop in the cache. `PackageStampedLocator` therefore keys every
hydftc function on the content of the whole package as well (`package_digest`), so an edit to
any module is picked up by the next run, with no cache to delete by hand. It is the first
locator of `PackageCache`, the disk cache of hydftc's own functions only (the decorators of
`hydftc.compiler.jit` give it to every function they compile): numba's own cache classes and
locator list are left as they are, for every other numba user in the process.

numba's index of a cached function pickles the argument types of every signature it holds. A
hydftc function called with a type defined elsewhere (a user's NamedTuple, a test module's) has
that type's module in its index, and every later process that cannot import that module failed
on the index (`ModuleNotFoundError` from numba's cache, for a run that never saw the type).
`PackageCache` therefore reads its index with `TolerantIndex`, for which an index that cannot be
unpickled here counts as empty: a cache miss, compiled and re-indexed, never an error. numba's
own `IndexDataCacheFile` is not touched.
"""

from __future__ import annotations

import functools
import hashlib
import warnings
from pathlib import Path

from numba.core import caching

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # hydftc/


@functools.lru_cache(maxsize=1)
def package_digest() -> str:
    """SHA-256 of every Python source of the hydftc package (paths and contents), hex."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE_DIR).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _standard_locators() -> list:
    """Numba's own locators (public names since numba 0.62, private before)."""
    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator",
             "IPythonCacheLocator", "ZipCacheLocator")
    found = (getattr(caching, name, None) or getattr(caching, f"_{name}", None) for name in names)
    return [locator for locator in found if locator is not None]


class PackageStampedLocator(caching._CacheLocator):
    """numba's usual cache location for a hydftc file, stamped with the package's content."""

    def __init__(self, inner) -> None:
        self._inner = inner
        self._py_file = inner._py_file

    def get_cache_path(self) -> str:
        """Where numba would cache the function anyway."""
        return self._inner.get_cache_path()

    def get_source_stamp(self):
        """The file's own stamp and the digest of the package it may inline from."""
        return self._inner.get_source_stamp(), package_digest()

    def get_disambiguator(self) -> str:
        """As numba's own locator."""
        return self._inner.get_disambiguator()

    @classmethod
    def from_function(cls, py_func, py_file):
        """A locator for functions defined in hydftc's own files, else None."""
        try:
            Path(py_file).resolve().relative_to(PACKAGE_DIR)
        except (ValueError, OSError):
            return None
        for standard in _standard_locators():
            inner = standard.from_function(py_func, py_file)
            if inner is not None:
                return cls(inner)
        return None


class TolerantIndex(caching.IndexDataCacheFile):
    """numba's index of one function; one naming a type not importable here is empty.

    An index written before a rename names the old type: it unpickles through the deprecated
    alias silently (the warning is for users' code, not for a cache), and one whose type is gone
    reads as empty, so the function is compiled and re-indexed.
    """

    def _load_index(self) -> dict:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                return super()._load_index()
        except (ImportError, AttributeError):  # a module or a class of a signature is missing
            return {}


class PackageCacheImpl(caching.CompileResultCacheImpl):
    """numba's cache of compiled functions, located by `PackageStampedLocator` first."""

    _locator_classes = [PackageStampedLocator, *_standard_locators()]  # type: ignore[list-item]


class PackageCache(caching.FunctionCache):
    """The disk cache of one hydftc function: package-stamped, its index read by `TolerantIndex`."""

    _impl_class = PackageCacheImpl

    def __init__(self, py_func) -> None:
        super().__init__(py_func)
        self._cache_file = TolerantIndex(cache_path=self._cache_path,
                                         filename_base=self._impl.filename_base,
                                         source_stamp=self._impl.locator.get_source_stamp())
