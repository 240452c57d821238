"""The hydraulic annotation of a URDF: ``<hydftc:...>`` elements -> :class:`ActuatorSpec`.

URDF has no notion of a hydraulic actuator, so hydftc adds a small, flat XML extension in its own
namespace. urdfdom (Pinocchio's parser) and yourdfpy ignore elements they do not know, so an
annotated file stays a valid URDF for every other tool.

Specification
-------------
The namespace URI is ``https://github.com/hydftc/hydftc/urdf``; the prefix used below is ``hydftc``
(any prefix bound to that URI works). All annotation elements are children of ``<robot>``::

    <robot name="hyq_leg" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">
      <hydftc:end_effector frame="foot"/>
      <hydftc:actuator name="hip_cylinder" joint="hip_fe" type="cylinder">
        <hydftc:pivots base="hip_cylinder_base" rod="hip_cylinder_rod"/>
        <hydftc:cylinder bore="0.016" rod="0.010" stroke="0.080" retracted_length="0.281"
                         volume_cap="9.65e-6" volume_rod="5.88e-6"/>
        <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-12" u_max="12"/>
        <hydftc:supply pressure="16e6" return_pressure="3e5"/>
        <hydftc:fluid bulk_modulus="1.25e9"/>
        <hydftc:leakage nominal="1e-15"/>
        <hydftc:friction viscous="50" coulomb="5"/>
        <hydftc:end_stop stiffness="4.0e6" damping="1.1e3"/>  <!-- optional -->
      </hydftc:actuator>
    </robot>

``<hydftc:end_effector frame>`` (exactly one): name of the frame (link) that is the end effector.

``<hydftc:supply_sensor supply>`` (optional, at most one per supply): a supply-pressure
transducer at the supply port of every valve on that supply (docs/assumptions.md A130). Every
actuator is on the supply ``main`` (`DEFAULT_SUPPLY`), the one name ``supply`` may take.
It adds the measured supply pressure to what the controller and the diagnosers see, and the
fault type ``supply_sensor`` (bias, gain, stuck) to the catalogue.

``<hydftc:actuator name joint type [valve]>`` (at least one per non-fixed joint): ``name``
unique, ``joint`` the URDF joint it drives, ``type`` = ``cylinder``, ``rotary`` (a vane actuator
whose chambers change with the angle) or ``motor``; the optional ``valve`` names a valve group:
the actuators of one group (twin cylinders on one joint) share one valve, one supply and one
pressure pair (`hydftc.model.valve_groups`), and exactly one of them declares the group's
``<hydftc:valve>``. Without ``valve`` an actuator has its own valve, and a joint has one valve.
Children, each exactly once (``end_stop`` at most once; ``valve`` on one member of a group),
all attributes required, all values SI:

=================  ==========================================================================
element            attributes
=================  ==========================================================================
``pivots``         (cylinder only) ``base``, ``rod``: frame names of the two pins, on any two
                   bodies whose chain contains the joint (usually its parent and child; a
                   cylinder across several joints makes c depend on all of them, and J_a^T
                   must then stay invertible over the joint ranges, checked at load).
                   The cylinder length c is the pin-to-pin distance [m].
``linkage``        (cylinder only, instead of ``pivots``) the cylinder drives a revolute joint
                   through a four-bar (`hydftc.model.linkage`): ``base`` cylinder base pin and
                   ``ground`` rocker pivot (frames on the joint's parent body), ``output``
                   coupler pivot (a frame on its child body), ``rocker`` |ground-pin| [m],
                   ``coupler`` |output-pin| [m], ``branch`` = ``left`` or ``right``: the side
                   of the line ground -> output on which the pin lies, seen with the joint
                   axis pointing at the viewer. c is the length from ``base`` to that pin
                   [m]; the rocker's and the coupler's masses are neglected.
``cylinder``       (cylinder only) ``bore``, ``rod`` diameters [m] (rod < bore), ``stroke`` [m],
                   ``retracted_length`` pin-to-pin length when fully retracted [m],
                   ``volume_cap``, ``volume_rod`` chamber volumes at mid-stroke [m^3].
``rotary``         (rotary only) ``displacement`` [m^3/rad], ``volume_cap``, ``volume_rod``
                   chamber volumes at the joint's mid-range [m^3].
``motor``          (motor only) a hydraulic motor on a revolute joint: ``displacement``
                   [m^3/rad], ``volume_a``, ``volume_b`` the constant volumes of oil between
                   the valve and each motor port [m^3] (they do not change with the angle).
``valve``          ``flow_gain`` k_q [m^2/(s sqrt(Pa))], ``spool_gain`` k_u [m/V],
                   ``u_min`` < ``u_max`` command limits [V] (in a valve group: the group's
                   valve, on one member only).
``supply``         ``pressure`` Ps [Pa] > ``return_pressure`` Pr [Pa] >= 0.
``fluid``          ``bulk_modulus`` [Pa] > 0.
``leakage``        ``nominal`` internal leakage coefficient C0 [m^3/(s Pa)] >= 0.
``friction``       actuator friction: ``viscous`` [N s/m] (rotary: [N m s/rad]) >= 0,
                   ``coulomb`` [N] (rotary: [N m]) >= 0.
``end_stop``       (optional) contact at both ends of the stroke (rotary: of the joint range):
                   ``stiffness`` [N/m] (rotary: [N m/rad]) >= 0, ``damping`` [N s/m]
                   (rotary: [N m s/rad]) >= 0; 0 and 0 switch the end stops off. Without it,
                   defaults from the stroke and the piston mass (`hydftc.actuators.end_stop`).
=================  ==========================================================================

Chamber volumes follow V1 = V01 + A1 (c - c_mid), V2 = V02 - A2 (c - c_mid), with
A1 = pi bore^2 / 4, A2 = pi (bore^2 - rod^2) / 4 and c_mid = retracted_length + stroke / 2.
A rotary actuator has A1 = A2 = displacement; its c is the joint angle relative to the joint's
mid-range, c = q - (q_min + q_max) / 2, so c_mid = 0, retracted_length = -(q_max - q_min) / 2 and
stroke = q_max - q_min. A URDF ``continuous`` joint (no limits) takes a ``motor`` only, without
``<hydftc:end_stop>``: its c is the unbounded angle itself, its stroke infinite.

Numbers are ``xsd:double`` literals (see :mod:`hydftc.model.xsd`): ``4_65e-4``, ``nan`` or
``inf`` are errors, not 0.0465 or a non-finite value.

Names (``name``, ``joint``, ``valve``, and the frames of ``end_effector``, ``pivots`` and
``linkage``) match `NAME_PATTERN`: ASCII letters, digits, ``_``, ``.`` and ``-``, starting with a
letter or ``_`` (they reach replay pages, records and tables; see docs/assumptions.md, A118).
``type`` and ``branch`` are one of their listed words.

Unknown elements in the namespace, unknown attributes and missing ones are errors; the message
suggests the nearest valid name. Geometric checks (stroke range, chamber volumes over the joint
range) need the kinematics and are done by :func:`hydftc.model.load_robot`.
"""

from __future__ import annotations

import difflib
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, TypeVar

import numpy as np

from hydftc.core.errors import ModelError
from hydftc.model.linkage import BRANCHES, LinkageSpec
from hydftc.model.xsd import xsd_double

_Length = TypeVar("_Length", float, np.ndarray)  # an actuator position, or an array of them

NAME_PATTERN = "[A-Za-z_][A-Za-z0-9_.-]*"
"""What a name in the annotation may be (actuators, valve groups, joints and frames it names)."""
NAME_CHARACTERS = "A-Z a-z 0-9 _ . - (a letter or _ first)"
"""`NAME_PATTERN` in words, for error messages."""
_NAME = re.compile(NAME_PATTERN)

NAMESPACE = "https://github.com/hydftc/hydftc/urdf"
"""XML namespace URI of the hydftc annotation."""

_KINDS = ("cylinder", "rotary", "motor")
ROTATING_KINDS = ("rotary", "motor")
"""Actuator types whose coordinate is the joint angle (c = q - mid-range)."""
_COMMON = ("valve", "supply", "fluid", "leakage", "friction")
_OPTIONAL = ("end_stop",)
_TRANSMISSIONS = ("pivots", "linkage")  # a cylinder has exactly one of them
_CHILDREN = {"cylinder": (*_TRANSMISSIONS, "cylinder", *_COMMON, *_OPTIONAL),
             "rotary": ("rotary", *_COMMON, *_OPTIONAL),
             "motor": ("motor", *_COMMON, *_OPTIONAL)}

# attribute -> (unit, constraint) with constraint in {"name", "word", "positive", "nonnegative",
# "real"}: a "name" matches NAME_PATTERN, a "word" is one of a fixed list (checked by its reader)
_SCHEMA: dict[str, dict[str, tuple[str, str]]] = {
    "end_effector": {"frame": ("", "name")},
    "supply_sensor": {"supply": ("", "name")},
    "actuator": {"name": ("", "name"), "joint": ("", "name"), "type": ("", "word"),
                 "valve": ("", "name")},
    "pivots": {"base": ("", "name"), "rod": ("", "name")},
    "linkage": {
        "base": ("", "name"), "ground": ("", "name"), "output": ("", "name"),
        "rocker": ("m", "positive"), "coupler": ("m", "positive"), "branch": ("", "word"),
    },
    "cylinder": {
        "bore": ("m", "positive"),
        "rod": ("m", "positive"),
        "stroke": ("m", "positive"),
        "retracted_length": ("m", "positive"),
        "volume_cap": ("m^3", "positive"),
        "volume_rod": ("m^3", "positive"),
    },
    "rotary": {
        "displacement": ("m^3/rad", "positive"),
        "volume_cap": ("m^3", "positive"),
        "volume_rod": ("m^3", "positive"),
    },
    "motor": {
        "displacement": ("m^3/rad", "positive"),
        "volume_a": ("m^3", "positive"),
        "volume_b": ("m^3", "positive"),
    },
    "valve": {
        "flow_gain": ("m^2/(s sqrt(Pa))", "positive"),
        "spool_gain": ("m/V", "positive"),
        "u_min": ("V", "real"),
        "u_max": ("V", "real"),
    },
    "supply": {"pressure": ("Pa", "positive"), "return_pressure": ("Pa", "nonnegative")},
    "fluid": {"bulk_modulus": ("Pa", "positive")},
    "leakage": {"nominal": ("m^3/(s Pa)", "nonnegative")},
    "friction": {"viscous": ("N s/m", "nonnegative"), "coulomb": ("N", "nonnegative")},
    "end_stop": {"stiffness": ("N/m", "nonnegative"), "damping": ("N s/m", "nonnegative")},
}
_OPTIONAL_ATTRIBUTES = {"actuator": ("valve",)}  # element -> attributes that may be absent
_ALLOWED = {"positive": "> 0", "nonnegative": ">= 0", "real": "a finite number"}


@dataclass(frozen=True)
class ActuatorSpec:
    """One hydraulic actuator, all values SI.

    Attributes:
        name: Actuator name.
        joint: Name of the joint it drives.
        joint_index: 0-based index of that joint in q and v.
        kind: ``"cylinder"``, ``"rotary"`` or ``"motor"``.
        base_frame: Frame of the cylinder's base pin (None for a rotary actuator).
        rod_frame: Frame of the cylinder's rod-end pin (None for a rotary actuator).
        bore: Bore diameter [m] (None for a rotary actuator).
        rod: Rod diameter [m] (None for a rotary actuator).
        area_cap: Cap-side piston area A1 = pi bore^2 / 4 [m^2] (rotary: displacement [m^3/rad]).
        area_rod: Annulus area A2 = pi (bore^2 - rod^2) / 4 [m^2] (rotary: displacement).
        stroke: Stroke [m] (rotary: joint range [rad]; inf for a motor on a continuous joint).
        retracted_length: Pin-to-pin length fully retracted [m] (rotary: -range / 2 [rad];
            -inf on a continuous joint).
        mid_length: retracted_length + stroke / 2 [m] (rotary: 0, c being q - mid-range).
        volume_cap: Cap chamber volume V01 at mid_length [m^3].
        volume_rod: Rod chamber volume V02 at mid_length [m^3].
        flow_gain: Valve flow gain k_q [m^2/(s sqrt(Pa))].
        spool_gain: Spool gain k_u [m/V].
        u_min: Lowest valve command [V].
        u_max: Highest valve command [V].
        supply_pressure: Supply pressure Ps [Pa].
        return_pressure: Return pressure Pr [Pa].
        bulk_modulus: Effective bulk modulus beta_e [Pa].
        leakage_nominal: Nominal internal leakage coefficient C0 [m^3/(s Pa)].
        viscous_friction: Actuator viscous friction [N s/m] (rotary: [N m s/rad]).
        coulomb_friction: Actuator Coulomb friction [N] (rotary: [N m]).
        end_stop_stiffness: End-stop stiffness [N/m] (rotary: [N m/rad]); None: the default of
            `hydftc.actuators.end_stop`.
        end_stop_damping: End-stop damping [N s/m] (rotary: [N m s/rad]); None: the default.
        linkage: The four-bar through which the cylinder drives its joint
            (`hydftc.model.linkage`), or None (pins on the bodies themselves).
        valve: Name of the valve group the actuator belongs to (its ``valve`` attribute), or
            None (a valve of its own); the valve fields above are the group's.
    """

    name: str
    joint: str
    joint_index: int
    kind: str
    base_frame: str | None
    rod_frame: str | None
    bore: float | None
    rod: float | None
    area_cap: float
    area_rod: float
    stroke: float
    retracted_length: float
    mid_length: float
    volume_cap: float
    volume_rod: float
    flow_gain: float
    spool_gain: float
    u_min: float
    u_max: float
    supply_pressure: float
    return_pressure: float
    bulk_modulus: float
    leakage_nominal: float
    viscous_friction: float
    coulomb_friction: float
    end_stop_stiffness: float | None = None
    end_stop_damping: float | None = None
    linkage: LinkageSpec | None = None
    valve: str | None = None

    def chamber_volumes(self, c: _Length) -> tuple[_Length, _Length]:
        """Chamber volumes at actuator position c.

        Args:
            c: Cylinder length [m] (rotary: joint angle relative to mid-range [rad]), a number
                or an array of them.

        Returns:
            (V1, V2): cap and rod chamber volumes [m^3].
        """
        if self.kind == "motor":  # constant line and port volumes
            return self.volume_cap + 0.0 * c, self.volume_rod + 0.0 * c
        dc = c - self.mid_length
        return self.volume_cap + self.area_cap * dc, self.volume_rod - self.area_rod * dc


class JointInfo(NamedTuple):
    """What the annotation parser needs to know about a non-fixed joint."""

    q_index: int  # 0-based index in q / v
    lower: float  # [rad] or [m]; -inf on a continuous joint
    upper: float  # [rad] or [m]; +inf on a continuous joint
    continuous: bool = False  # URDF type="continuous": unbounded angle, a motor only


class ParsedActuator(NamedTuple):
    """One ``<hydftc:actuator>`` as parsed, before its valve group is resolved.

    `hydftc.model.valve_groups.resolve_valves` checks the groups and fills in the valve fields
    of the members that declare no ``<hydftc:valve>`` (NaN until then).
    """

    spec: ActuatorSpec
    where: str  # "<file>: <hydftc:actuator> '<name>'", for error messages
    children: dict[str, Any]  # its child elements (`_Element`) by local name


class Annotations(NamedTuple):
    """The parsed annotation of one URDF."""

    end_effector: str
    actuators: tuple[ParsedActuator, ...]  # every actuator, ordered by joint index
    supply_sensors: tuple[str, ...] = ()  # supplies with a supply-pressure sensor, file order


DEFAULT_SUPPLY = "main"
"""The supply of every actuator (the annotation names none: one pump feeds the machine)."""


def read_xml(path: Path) -> ET.Element:
    """Read and parse an XML file.

    Args:
        path: File to read.

    Returns:
        The root element.

    Raises:
        ModelError: The file is missing, unreadable or not well-formed XML.
    """
    if not path.is_file():
        raise ModelError(f"{path}: robot description not found (no such file)")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        hint = ""
        if "unbound prefix" in str(exc):
            hint = f'; declare xmlns:hydftc="{NAMESPACE}" on <robot>'
        raise ModelError(f"{path.name}: malformed XML: {exc}{hint}") from exc
    if root.tag != "robot":
        raise ModelError(f"{path.name}: root element is <{root.tag}>, a URDF needs <robot>")
    return root


def _local(tag: str) -> str | None:
    """Local name of an element in the hydftc namespace, or None for any other element."""
    prefix = "{" + NAMESPACE + "}"
    return tag[len(prefix) :] if tag.startswith(prefix) else None


def _nearest(word: str, choices: Collection[str]) -> str:
    """A ' Did you mean ...?' suffix, or an empty string."""
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" Did you mean '{close[0]}'?" if close else ""


class _Element:
    """One annotation element with the context needed for one-line error messages."""

    def __init__(self, elem: ET.Element, source: str, owner: str) -> None:
        self.elem = elem
        self.tag = _local(elem.tag) or elem.tag
        self.where = f"{source}: <hydftc:{self.tag}>{owner}"
        self._check_attributes()

    def fail(self, attr: str, value: object, unit: str, allowed: str) -> ModelError:
        """Build the error for attribute ``attr`` having the disallowed ``value``."""
        shown = f"{value} {unit}".strip() if unit else f"'{value}'"
        return ModelError(f"{self.where}: attribute '{attr}' = {shown} must be {allowed}")

    def _check_attributes(self) -> None:
        schema = _SCHEMA[self.tag]
        for attr in self.elem.attrib:
            if attr not in schema:
                raise ModelError(
                    f"{self.where}: unknown attribute '{attr}'; allowed: "
                    f"{', '.join(schema)}.{_nearest(attr, schema)}"
                )
        for attr in schema:
            if attr not in self.elem.attrib and attr not in _OPTIONAL_ATTRIBUTES.get(self.tag, ()):
                raise ModelError(f"{self.where}: missing attribute '{attr}'")

    def text(self, attr: str) -> str:
        """A name- or word-valued attribute (non-empty; a name matches `NAME_PATTERN`)."""
        value = self.elem.attrib[attr].strip()
        if not value:
            raise self.fail(attr, value, "", "a non-empty name")
        if _SCHEMA[self.tag][attr][1] == "name" and not _NAME.fullmatch(value):
            raise ModelError(  # repr: a newline or a control character in the name stays visible
                f"{self.where}: attribute '{attr}' = {value!r} is not a name; allowed "
                f"characters: {NAME_CHARACTERS}"
            )
        return value

    def number(self, attr: str) -> float:
        """A numeric attribute, checked against its schema constraint."""
        unit, constraint = _SCHEMA[self.tag][attr]
        raw = self.elem.attrib[attr]
        value = xsd_double(raw)
        if value is None:
            raise self.fail(attr, raw, "", f"a decimal number (xsd:double) [{unit}]")
        ok = math.isfinite(value) and (
            constraint == "real"
            or (constraint == "positive" and value > 0.0)
            or (constraint == "nonnegative" and value >= 0.0)
        )
        if not ok:
            raise self.fail(attr, value, unit, _ALLOWED[constraint])
        return value

    def numbers(self) -> dict[str, float]:
        """All numeric attributes of the element."""
        return {attr: self.number(attr) for attr in _SCHEMA[self.tag]}


def _children(actuator: _Element, kind: str, source: str, name: str) -> dict[str, _Element]:
    """The actuator's child elements by local name, each required exactly once.

    A member of a valve group (``valve`` attribute) may leave out ``<hydftc:valve>``: one member
    declares the group's (checked by `hydftc.model.valve_groups`).
    """
    optional = (*_OPTIONAL, *_TRANSMISSIONS, *(("valve",) if "valve" in actuator.elem.attrib
                                                else ()))
    owner = f" of actuator '{name}'"
    allowed = _CHILDREN[kind]
    found: dict[str, _Element] = {}
    for child in actuator.elem:
        tag = _local(child.tag)
        if tag is None:
            continue
        if tag not in allowed:
            raise ModelError(
                f"{actuator.where}: unknown child <hydftc:{tag}> for type '{kind}'; allowed: "
                f"{', '.join(allowed)}.{_nearest(tag, allowed)}"
            )
        if tag in found:
            raise ModelError(f"{actuator.where}: <hydftc:{tag}> given twice")
        found[tag] = _Element(child, source, owner)
    for tag in allowed:
        if tag not in found and tag not in optional:
            raise ModelError(f"{actuator.where}: missing child <hydftc:{tag}>")
    given = [tag for tag in _TRANSMISSIONS if tag in found]
    if kind == "cylinder" and len(given) != 1:
        raise ModelError(
            f"{actuator.where}: a cylinder needs exactly one of <hydftc:pivots> (pins on the "
            f"bodies) or <hydftc:linkage> (a four-bar), found "
            f"{' and '.join(f'<hydftc:{tag}>' for tag in given) or 'none'}"
        )
    return found


def _check_frame(el: _Element, attr: str, frames: Collection[str]) -> str:
    """A frame-valued attribute that must name an existing frame."""
    frame = el.text(attr)
    if frame not in frames:
        raise ModelError(
            f"{el.where}: attribute '{attr}' = '{frame}' is not a frame of the URDF."
            f"{_nearest(frame, frames)}"
        )
    return frame


def _geometry(ch: dict[str, _Element], kind: str, joint: JointInfo) -> dict[str, Any]:
    """Kind-specific fields of ActuatorSpec (areas, stroke, volumes)."""
    if kind in ROTATING_KINDS:
        p = ch[kind].numbers()
        span = joint.upper - joint.lower  # [rad]
        return dict(
            bore=None, rod=None, area_cap=p["displacement"], area_rod=p["displacement"],
            stroke=span, retracted_length=-span / 2.0, mid_length=0.0,
            volume_cap=p.get("volume_cap", p.get("volume_a")),
            volume_rod=p.get("volume_rod", p.get("volume_b")),
        )  # fmt: skip
    cyl = ch["cylinder"]
    p = cyl.numbers()
    if p["rod"] >= p["bore"]:
        raise cyl.fail("rod", p["rod"], "m", f"smaller than bore = {p['bore']} m")
    return dict(
        bore=p["bore"], rod=p["rod"], area_cap=math.pi * p["bore"] ** 2 / 4.0,
        area_rod=math.pi * (p["bore"] ** 2 - p["rod"] ** 2) / 4.0, stroke=p["stroke"],
        retracted_length=p["retracted_length"],
        mid_length=p["retracted_length"] + p["stroke"] / 2.0,
        volume_cap=p["volume_cap"], volume_rod=p["volume_rod"],
    )  # fmt: skip


UNDECLARED_VALVE = {"flow_gain": math.nan, "spool_gain": math.nan, "u_min": math.nan,
                    "u_max": math.nan}
"""The valve fields of a group member that declares no <hydftc:valve> (filled in from the group)."""


def _hydraulics(ch: dict[str, _Element]) -> dict[str, float]:
    """Valve, supply, fluid, leakage and friction fields of ActuatorSpec."""
    valve = ch["valve"].numbers() if "valve" in ch else UNDECLARED_VALVE
    supply = ch["supply"].numbers()
    if valve["u_min"] >= valve["u_max"]:
        raise ch["valve"].fail(
            "u_min", valve["u_min"], "V", f"smaller than u_max = {valve['u_max']} V"
        )
    if supply["return_pressure"] >= supply["pressure"]:
        raise ch["supply"].fail(
            "return_pressure", supply["return_pressure"], "Pa",
            f"smaller than pressure = {supply['pressure']} Pa",
        )  # fmt: skip
    friction = ch["friction"].numbers()
    return dict(
        flow_gain=valve["flow_gain"], spool_gain=valve["spool_gain"],
        u_min=valve["u_min"], u_max=valve["u_max"],
        supply_pressure=supply["pressure"], return_pressure=supply["return_pressure"],
        bulk_modulus=ch["fluid"].number("bulk_modulus"),
        leakage_nominal=ch["leakage"].number("nominal"),
        viscous_friction=friction["viscous"], coulomb_friction=friction["coulomb"],
    )  # fmt: skip


def _actuator(
    elem: ET.Element, source: str, joints: Mapping[str, JointInfo], frames: Collection[str]
) -> ParsedActuator:
    """Parse one ``<hydftc:actuator>`` element."""
    act = _Element(elem, source, "")
    name = act.text("name")
    act.where = f"{source}: <hydftc:actuator> '{name}'"
    kind = act.text("type")
    if kind not in _KINDS:
        raise act.fail("type", kind, "", f"one of {', '.join(_KINDS)}.{_nearest(kind, _KINDS)}")
    joint = act.text("joint")
    if joint not in joints:
        raise act.fail(
            "joint", joint, "", f"a non-fixed joint of the URDF ({', '.join(joints)})."
            f"{_nearest(joint, joints)}"
        )  # fmt: skip
    ch = _children(act, kind, source, name)
    if joints[joint].continuous:
        _check_continuous(act, kind, joint, ch)
    base = rod = linkage = None
    if "pivots" in ch:
        base = _check_frame(ch["pivots"], "base", frames)
        rod = _check_frame(ch["pivots"], "rod", frames)
        if base == rod:
            raise ch["pivots"].fail("rod", rod, "", "a frame other than base")
    if "linkage" in ch:
        linkage = _linkage(ch["linkage"], frames)
        base = linkage.base
    valve = act.text("valve") if "valve" in act.elem.attrib else None
    spec = ActuatorSpec(
        name=name, joint=joint, joint_index=joints[joint].q_index, kind=kind,
        base_frame=base, rod_frame=rod,
        **_geometry(ch, kind, joints[joint]), **_hydraulics(ch), **_end_stop(ch),
        linkage=linkage, valve=valve,
    )  # fmt: skip
    return ParsedActuator(spec, act.where, ch)


def _check_continuous(act: _Element, kind: str, joint: str, ch: dict[str, _Element]) -> None:
    """A continuous joint turns without limits: only a motor, and no end stops, can drive it."""
    if kind != "motor":
        what = {"cylinder": "a cylinder", "rotary": "a rotary vane actuator"}[kind]
        if "linkage" in ch:
            what += " through a <hydftc:linkage>"
        raise act.fail("type", kind, "", f"'motor' on continuous joint '{joint}' ({what} has a "
                       "limited range: make the joint revolute with limits)")  # fmt: skip
    if "end_stop" in ch:
        raise ModelError(
            f"{ch['end_stop'].where}: <hydftc:end_stop> on continuous joint '{joint}'; allowed: "
            "none (a continuous joint has no range ends)"
        )


def _linkage(el: _Element, frames: Collection[str]) -> LinkageSpec:
    """A ``<hydftc:linkage>``: its three pin frames, bar lengths and branch."""
    pins = {attr: _check_frame(el, attr, frames) for attr in ("ground", "base", "output")}
    if len(set(pins.values())) < len(pins):
        raise el.fail("output", pins["output"], "", "three different frames for ground, base "
                      "and output")  # fmt: skip
    branch = el.text("branch")
    if branch not in BRANCHES:
        raise el.fail("branch", branch, "", f"one of {', '.join(BRANCHES)}."
                      f"{_nearest(branch, BRANCHES)}")  # fmt: skip
    return LinkageSpec(**pins, rocker=el.number("rocker"), coupler=el.number("coupler"),
                       branch=BRANCHES[branch])  # fmt: skip


def _end_stop(ch: dict[str, _Element]) -> dict[str, float]:
    """End-stop fields of ActuatorSpec: those of ``<hydftc:end_stop>``, if given."""
    if "end_stop" not in ch:
        return {}
    p = ch["end_stop"].numbers()
    return dict(end_stop_stiffness=p["stiffness"], end_stop_damping=p["damping"])


def _end_effector(root: ET.Element, source: str, frames: Collection[str]) -> str:
    """The single ``<hydftc:end_effector>`` frame."""
    elems = [e for e in root if _local(e.tag) == "end_effector"]
    if len(elems) != 1:
        raise ModelError(
            f"{source}: <robot> needs exactly one <hydftc:end_effector frame=...>, "
            f"found {len(elems)}"
        )
    return _check_frame(_Element(elems[0], source, ""), "frame", frames)


def _check_coverage(
    specs: list[ActuatorSpec], source: str, joints: Mapping[str, JointInfo]
) -> None:
    """At least one actuator per non-fixed joint, unique actuator names.

    How many valves drive a joint is checked with the valve groups
    (`hydftc.model.valve_groups`).
    """
    names = [s.name for s in specs]
    for name in names:
        if names.count(name) > 1:
            raise ModelError(f"{source}: actuator name '{name}' is used more than once")
    for joint in joints:
        driving = [s.name for s in specs if s.joint == joint]
        if not driving:
            raise ModelError(
                f"{source}: joint '{joint}' is not actuated; every non-fixed joint needs one "
                "<hydftc:actuator joint=...> (or make the joint fixed)"
            )


def parse_annotations(
    root: ET.Element, source: str, joints: Mapping[str, JointInfo], frames: Collection[str]
) -> Annotations:
    """Parse and check the hydftc annotation of a URDF.

    Args:
        root: The ``<robot>`` element.
        source: File name used in error messages.
        joints: Non-fixed joints of the model by name.
        frames: Names of all frames of the model.

    Returns:
        The end-effector frame and the actuators ordered by joint index (in the order of the
        file on one joint), their valve groups not yet resolved
        (`hydftc.model.valve_groups.resolve_valves` does).

    Raises:
        ModelError: An element or attribute is missing, unknown or out of range, the
            actuators leave a joint without one.
    """
    parsed = []
    for elem in root:
        tag = _local(elem.tag)
        if tag in (None, "end_effector", "supply_sensor"):
            continue
        if tag != "actuator":
            allowed = ("actuator", "end_effector", "supply_sensor")
            raise ModelError(
                f"{source}: unknown element <hydftc:{tag}> under <robot>; allowed: "
                f"{', '.join(allowed)}.{_nearest(tag, allowed)}"
            )
        parsed.append(_actuator(elem, source, joints, frames))
    _check_coverage([p.spec for p in parsed], source, joints)
    end_effector = _end_effector(root, source, frames)
    return Annotations(end_effector, tuple(sorted(parsed, key=lambda p: p.spec.joint_index)),
                       _supply_sensors(root, source))


def _supply_sensors(root: ET.Element, source: str) -> tuple[str, ...]:
    """The supplies named by ``<hydftc:supply_sensor supply>`` (each at most once).

    Every actuator is on `DEFAULT_SUPPLY` (the annotation names no other supply), so that is
    the one supply a sensor may name.
    """
    names: list[str] = []
    for elem in (e for e in root if _local(e.tag) == "supply_sensor"):
        el = _Element(elem, source, "")
        supply = el.text("supply")
        if supply != DEFAULT_SUPPLY:
            raise el.fail("supply", supply, "", f"a supply of the robot: {DEFAULT_SUPPLY}")
        if supply in names:
            raise ModelError(f"{el.where}: supply '{supply}' has a supply sensor already")
        names.append(supply)
    return tuple(names)
