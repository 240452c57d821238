"""Old names kept for one release: a `DeprecationWarning` that names the new one.

Every deprecated name of hydftc goes through `warn_renamed`, so the message reads the same
everywhere and says when the old name goes (`REMOVED_IN`). A module keeps its old names with
`renamed_attributes`, for its module-level ``__getattr__`` (PEP 562): an old name is looked up
only when it is used, and warns then.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping
from typing import Any

REMOVED_IN = "0.3.0"
"""The release that drops the names deprecated in 0.2.0."""


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that `old` is deprecated in favour of `new` (`DeprecationWarning`).

    Args:
        old: The deprecated name, as a user writes it (e.g. ``hydftc.LoadedRun``).
        new: What to write instead.
        stacklevel: Frames between the user's line and this call, plus one (3: the caller
            of the function that calls this).
    """
    warnings.warn(f"{old} is deprecated and will be removed in hydftc {REMOVED_IN}; use {new}",
                  DeprecationWarning, stacklevel=stacklevel)


def renamed_attributes(module: str, renames: Mapping[str, str]) -> Callable[[str], Any]:
    """A module-level ``__getattr__`` serving `renames` (old name -> ``"module:name"``), warned.

    Args:
        module: The module's name (``__name__``), for the messages.
        renames: Each deprecated attribute and where its new name lives, as
            ``"package.module:name"``.
    """

    def __getattr__(name: str) -> Any:
        if name not in renames:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        where, new = renames[name].split(":")
        warn_renamed(f"{module}.{name}", f"{where}.{new}")
        return getattr(importlib.import_module(where), new)

    return __getattr__
