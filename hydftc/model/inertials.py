"""Checks of every ``<link><inertial>`` of a URDF, read from the XML itself.

urdfdom drops an ``<inertial>`` whose numbers it cannot parse (``mass="nan"``, ``"heavy"``,
``ixx="inf"``) and the link silently becomes massless; it accepts a negative mass or an inertia
that no rigid body has. hydftc reads each inertial itself, before Pinocchio builds the model:

* at most one ``<inertial>`` per link; a link without one is massless (URDF's rule, used for
  frames such as the cylinder pins);
* exactly one ``<mass value>`` [kg], finite and > 0;
* exactly one ``<inertia ixx ixy ixz iyy iyz izz>`` [kg m^2], all six present and finite; the
  matrix (symmetric by construction: URDF gives its upper triangle) must be positive definite and
  its principal moments I1 <= I2 <= I3 must satisfy the triangle inequality I1 + I2 >= I3 (a
  rigid body's moments do: I1 + I2 - I3 = 2 * sum of m r_3^2 >= 0);
* an optional ``<origin xyz rpy>``, three finite numbers each.

Every number must be an ``xsd:double`` literal (see :mod:`hydftc.model.xsd`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from hydftc.core.errors import ModelError
from hydftc.model.xsd import xsd_double, xsd_doubles

TRIANGLE_RTOL = 1e-6
"""Relative slack [-] of I1 + I2 >= I3 (times I3): moments printed with 7 significant digits
(a thin plate's Izz = Ixx + Iyy exactly) round by up to 5e-7 relative."""

_MOMENTS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_ORIGIN = {"xyz": "m", "rpy": "rad"}


def check_inertials(root: ET.Element, source: str) -> None:
    """Check the ``<inertial>`` of every ``<link>`` under ``<robot>``.

    Args:
        root: The ``<robot>`` element.
        source: File name used in error messages.

    Raises:
        ModelError: On a missing, duplicated, non-numeric, non-finite or non-physical value
            (one line naming the file, link, element, attribute, value and what is allowed).
    """
    for link in root.findall("link"):
        where = f"{source}: link '{link.get('name', '?')}'"
        inertials = link.findall("inertial")
        if len(inertials) > 1:
            raise ModelError(f"{where}: {len(inertials)} <inertial> elements; allowed: one")
        if inertials:
            check_inertial(inertials[0], f"{where} <inertial>")


def check_inertial(inertial: ET.Element, where: str) -> None:
    """Check one ``<inertial>`` element (rules in the module docstring).

    Args:
        inertial: The element.
        where: Prefix of error messages, e.g. "leg.urdf: link 'thigh' <inertial>".
    """
    mass = _number(_single(inertial, "mass", where), "value", f"{where} <mass>", "kg")
    if mass <= 0.0:
        raise ModelError(f"{where} <mass>: attribute 'value' = {mass} kg must be > 0 (a link "
                         "without mass has no <inertial>)")
    inertia = _single(inertial, "inertia", where)
    m = {name: _number(inertia, name, f"{where} <inertia>", "kg m^2") for name in _MOMENTS}
    _check_inertia_matrix(np.array([
        [m["ixx"], m["ixy"], m["ixz"]],
        [m["ixy"], m["iyy"], m["iyz"]],
        [m["ixz"], m["iyz"], m["izz"]],
    ]), f"{where} <inertia>")  # fmt: skip
    for origin in inertial.findall("origin"):
        for attr, unit in _ORIGIN.items():
            if attr in origin.attrib:
                _vector3(origin, attr, f"{where} <origin>", unit)


def _check_inertia_matrix(inertia: np.ndarray, where: str) -> None:
    """Positive definite, principal moments satisfying the triangle inequality; (3, 3)."""
    moments = np.linalg.eigvalsh(inertia)  # (3,) ascending [kg m^2]
    shown = ", ".join(f"{x:.6g}" for x in moments)
    if moments[0] <= 0.0:
        raise ModelError(
            f"{where}: principal moments [{shown}] kg m^2 must all be > 0 (a positive definite "
            "inertia)"
        )
    if moments[0] + moments[1] < moments[2] * (1.0 - TRIANGLE_RTOL):
        raise ModelError(
            f"{where}: principal moments [{shown}] kg m^2 violate the triangle inequality "
            f"I1 + I2 >= I3 ({moments[0] + moments[1]:.6g} < {moments[2]:.6g}); no rigid body "
            "has them"
        )


def _single(parent: ET.Element, tag: str, where: str) -> ET.Element:
    """The one child `tag` of `parent`."""
    found = parent.findall(tag)
    if len(found) != 1:
        raise ModelError(f"{where}: needs exactly one <{tag}>, found {len(found)}")
    return found[0]


def _number(elem: ET.Element, attr: str, where: str, unit: str) -> float:
    """A required, finite ``xsd:double`` attribute."""
    raw = elem.get(attr)
    if raw is None:
        raise ModelError(f"{where}: missing attribute '{attr}' [{unit}]")
    value = xsd_double(raw)
    if value is None or not math.isfinite(value):
        raise ModelError(
            f"{where}: attribute '{attr}' = '{raw}' must be a finite decimal number "
            f"(xsd:double) [{unit}]"
        )
    return value


def _vector3(elem: ET.Element, attr: str, where: str, unit: str) -> list[float]:
    """Three finite ``xsd:double`` numbers separated by whitespace."""
    raw = elem.get(attr, "")
    values = xsd_doubles(raw)
    if values is None or len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ModelError(
            f"{where}: attribute '{attr}' = '{raw}' must be three finite decimal numbers "
            f"(xsd:double) [{unit}]"
        )
    return values
