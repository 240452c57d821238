"""What every name registry shares: the closest name to a miss, and "module:attribute" imports.

The controller registry (`hydftc.controllers.registry`) and the diagnoser registry
(`hydftc.diagnosers.registry`) map names to objects or to lazily imported entry points; both
suggest the nearest registered name on a miss (Gymnasium's registry does the same with difflib).
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Sequence
from importlib.metadata import entry_points
from typing import Any, ClassVar, Generic, TypeVar

from hydftc.core.errors import RegistryError

T = TypeVar("T")

#: Lowest difflib ratio a registered name needs to be suggested for a miss [-].
SUGGESTION_CUTOFF = 0.4


def similarity(a: str, b: str) -> float:
    """Similarity ratio of two names by difflib [0, 1]."""
    return difflib.SequenceMatcher(None, a, b).ratio()


def closest_name(name: str, names: Sequence[str]) -> str | None:
    """The registered name closest to `name`, or None if none is close enough.

    Closest by difflib's ratio; among equally close names the first in sorted order
    (get_close_matches alone would prefer the largest string, 'bca' over 'bc2' for 'bc3').
    """
    ordered = sorted(names)
    close = difflib.get_close_matches(name, ordered, n=len(ordered), cutoff=SUGGESTION_CUTOFF)
    if not close:
        return None
    best = [c for c in close if similarity(name, c) == similarity(name, close[0])]
    return min(best)


def import_target(kind: str, name: str, target: str) -> Any:
    """The attribute named by the entry point `target` ("module:attribute") of `kind` `name`.

    Raises:
        RegistryError: If the module or the attribute cannot be imported.
    """
    module_name, _, attribute = target.partition(":")
    try:
        return getattr(importlib.import_module(module_name), attribute)
    except (ImportError, AttributeError) as err:
        raise RegistryError(f"{kind} {name!r}: cannot import {target!r} ({err})") from None


class EntryPointRegistry(Generic[T]):
    """Names -> objects or "module:attribute" entry points, imported on first use.

    A subclass names its `kind` (for messages) and its entry-point `group`, and may check what
    an imported entry is (`_checked`). Installed packages add entries through the group.
    """

    kind: ClassVar[str] = "entry"
    group: ClassVar[str] = ""

    def __init__(self) -> None:
        self._entries: dict[str, T | str] = {}
        self._plugins_loaded = False

    def register(self, name: str, entry: T | str, *, replace: bool = False) -> None:
        """Register `entry` (an object or "module:attribute") under `name`."""
        if not name.isidentifier():
            raise RegistryError(f"{self.kind} name {name!r} must be a Python identifier")
        if name in self._entries and not replace:
            raise RegistryError(f"{self.kind} {name!r} is already registered (use replace=True)")
        self._entries[name] = entry

    def unregister(self, name: str) -> None:
        """Remove `name` (tests, notebooks)."""
        self.entry(name)
        del self._entries[name]

    def names(self) -> list[str]:
        """Registered names, sorted, including installed plugins."""
        self._load_plugins()
        return sorted(self._entries)

    def entry(self, name: str) -> T:
        """The object registered under `name`, imported on first use.

        Raises:
            RegistryError: An unknown name (listing the registered ones, with the closest), or
                an entry point that cannot be imported or is not of this registry's kind.
        """
        self._load_plugins()
        if name not in self._entries:
            names = sorted(self._entries)
            close = closest_name(name, names)
            hint = f" Did you mean {close!r}?" if close else ""
            raise RegistryError(f"Unknown {self.kind} {name!r}; registered: {', '.join(names)}."
                                f"{hint}")
        entry = self._entries[name]
        if isinstance(entry, str):
            entry = self._checked(name, entry, import_target(self.kind, name, entry))
            self._entries[name] = entry
        return entry

    def _checked(self, name: str, target: str, entry: Any) -> T:
        """`entry`, imported from `target`, if it is what this registry holds."""
        return entry

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        for ep in entry_points(group=self.group):
            self._entries.setdefault(ep.name, ep.value)
