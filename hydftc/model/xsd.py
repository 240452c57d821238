"""Numbers in XML attributes, read as XML Schema ``xsd:double`` lexical forms.

Python's ``float()`` accepts more than XML does: ``"4_65e-4"`` (digit grouping, read as
0.0465), ``"infinity"``, ``"nan"`` and non-ASCII (e.g. Arabic-Indic) digits. A URDF and its
hydftc annotation are XML, so their numbers follow the ``xsd:double`` lexical space (XML Schema
1.1 Part 2, 3.3.5): an optional sign, ASCII digits with an optional decimal point, an optional
exponent, or one of ``INF``, ``+INF``, ``-INF``, ``NaN``; leading and trailing XML whitespace is
collapsed (the type's ``whiteSpace`` facet). Every such form is also read the same way by
urdfdom's ``std::stod``, so a value accepted here is the value Pinocchio uses.
"""

from __future__ import annotations

import re

_XSD_DOUBLE = re.compile(
    r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?INF|NaN"
)
_XML_WHITESPACE = " \t\n\r"


def xsd_double(raw: str) -> float | None:
    """The value of an ``xsd:double`` literal, or None if `raw` is not one.

    Args:
        raw: Attribute text.

    Returns:
        The number (may be inf or nan for ``INF`` / ``NaN``; overflow such as ``1e400`` gives
        inf), or None when the text is not an ``xsd:double`` lexical form.
    """
    text = raw.strip(_XML_WHITESPACE)
    if _XSD_DOUBLE.fullmatch(text) is None:
        return None
    return float(text)


def xsd_doubles(raw: str) -> list[float] | None:
    """A whitespace-separated list of ``xsd:double`` literals (e.g. ``xyz="0 0 -0.04"``).

    Returns:
        The numbers, or None if any item is not an ``xsd:double`` lexical form.
    """
    values = [xsd_double(item) for item in raw.split()]
    return None if any(v is None for v in values) else values  # type: ignore[return-value]
