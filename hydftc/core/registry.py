"""What every name registry shares: the closest name to a miss, and "module:attribute" imports.

The controller registry (`hydftc.controllers.registry`) and the diagnoser registry
(`hydftc.diagnosers.registry`) map names to objects or to lazily imported entry points; both
suggest the nearest registered name on a miss (Gymnasium's registry does the same with difflib).
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Sequence
from typing import Any

from hydftc.core.errors import RegistryError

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
