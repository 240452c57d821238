"""numba's disk cache keyed on the whole hydftc package, not on one file.

numba's disk cache keys a function on the content of its own file only, which is wrong for
code that inlines functions from other files (the loop inlines the plant, the faults, the law):
an edit there would leave a stale loop in the cache. `PackageStampedLocator` therefore keys every
hydftc function on the content of the whole package as well (`package_digest`), so an edit to
any module is picked up by the next run, with no cache to delete by hand. It is installed into
numba's list of cache locators when this module is imported, which ``hydftc/__init__.py`` does
before anything is compiled; it applies to hydftc's own files only.

numba's index of a cached function pickles the argument types of every signature it holds. A
hydftc function called with a type defined elsewhere (a user's NamedTuple, a test module's) has
that type's module in its index, and every later process that cannot import that module failed
on the index (`ModuleNotFoundError` from numba's cache, for a run that never saw the type).
`install_locator` therefore also makes an index that cannot be unpickled here count as empty:
a cache miss, compiled and re-indexed, never an error.
"""

from __future__ import annotations

import functools
import hashlib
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


def _tolerant(load_index):
    """The index loader of numba, with an index naming a type not importable here as empty."""

    @functools.wraps(load_index)
    def load(self) -> dict:
        try:
            return load_index(self)
        except (ImportError, AttributeError):  # a module or a class of a signature is missing
            return {}

    load.hydftc_tolerant = True  # type: ignore[attr-defined]
    return load


def install_locator() -> None:
    """Put `PackageStampedLocator` first in numba's cache locators, index loads tolerant (once)."""
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    if PackageStampedLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, PackageStampedLocator)
    index_file = caching.IndexDataCacheFile
    if not getattr(index_file._load_index, "hydftc_tolerant", False):
        setattr(index_file, "_load_index", _tolerant(index_file._load_index))
