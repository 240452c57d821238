"""numba's disk cache keyed on the whole hydftc package, not on one file.

numba's disk cache keys a function on the content of its own file only, which is wrong for
code that inlines functions from other files (the loop inlines the plant, the faults, the law):
an edit there would leave a stale loop in the cache. `PackageStampedLocator` therefore keys every
hydftc function on the content of the whole package as well (`package_digest`), so an edit to
any module is picked up by the next run, with no cache to delete by hand. It is installed into
numba's list of cache locators when this module is imported, which ``hydftc/__init__.py`` does
before anything is compiled; it applies to hydftc's own files only.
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


def install_locator() -> None:
    """Put `PackageStampedLocator` first in numba's cache locators (once)."""
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    if PackageStampedLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, PackageStampedLocator)
