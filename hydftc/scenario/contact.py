"""Contacts of the true plant with its surroundings: the ground plane and soil.

A contact acts at a named frame of the robot (a URDF link or frame) against a half-space, the
side of a plane (point p0, unit normal n) that n points away from. With the frame's origin at
p, its velocity v_p = J_p v, the gap g = (p - p0) . n and the depth d = max(0, -g):

- ``plane``: a compliant ground. Normal force Hunt-Crossley, F_n = max(0, k d (1 + alpha d_dot))
  with d_dot = -v_p . n (continuous at touch-down, never pulls; docs/assumptions.md A160);
  Coulomb friction regularised as F_t = -mu F_n v_t / sqrt(|v_t|^2 + v_s^2) on the tangential
  velocity v_t (A161).
- ``soil``: a bucket in soil. The same normal support, and a cutting resistance opposing the
  velocity that grows with depth and speed, the Fundamental Earthmoving Equation with McKyes'
  inertial term, F_s = w (gamma d^2 N_gamma + c d N_c + rho v^2 d N_a) (A162).

The force acts on the plant as J_p^T F (n,) [N m]; controllers and diagnosers never see it.
Every choice on the state is written with `select`, so the law traces into the generated
derivative kernel (`hydftc.plant.kernels`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample
from hydftc.core.errors import ConfigError, RegistryError
from hydftc.core.registry import closest_name
from hydftc.core.schema import Field, nonnegative, positive

#: Contact kinds, in code order (`Contacts.kind`).
CONTACT_KINDS = ("plane", "soil")
KIND_PLANE, KIND_SOIL = 0, 1
#: Standard gravity [m/s^2], for the soil's unit weight gamma = rho g (ISO 80000-3).
STANDARD_GRAVITY = 9.80665


class Contacts(NamedTuple):
    """The plant's contacts (k of them) as compiled-friendly arrays.

    Attributes:
        kind: Contact kind of each (k,) int64 (`CONTACT_KINDS`).
        frame: Tree-frame index of each contact frame (k,) int64 (`hydftc.plant.build_plant`).
        model_frame: Pinocchio frame id of each contact frame (k,) int64 (the oracle's).
        point: A point p0 of each plane (k, 3) [m], world frame.
        normal: Unit normal n of each plane (k, 3) [-], pointing out of the ground.
        stiffness: Normal stiffness k (k,) [N/m].
        damping: Hunt-Crossley damping alpha (k,) [s/m].
        friction: Coulomb coefficient mu (k,) [-] (plane).
        slip_velocity: Regularisation velocity v_s (k,) [m/s].
        width: Cutting width w (k,) [m] (soil).
        unit_weight: Soil unit weight gamma = rho g (k,) [N/m^3] (soil).
        cohesion: Soil cohesion c (k,) [Pa] (soil).
        density: Soil density rho (k,) [kg/m^3] (soil's inertial term).
        weight_factor: N_gamma (k,) [-] (soil).
        cohesion_factor: N_c (k,) [-] (soil).
        inertia_factor: N_a (k,) [-] (soil).
    """

    kind: np.ndarray
    frame: np.ndarray
    model_frame: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    friction: np.ndarray
    slip_velocity: np.ndarray
    width: np.ndarray
    unit_weight: np.ndarray
    cohesion: np.ndarray
    density: np.ndarray
    weight_factor: np.ndarray
    cohesion_factor: np.ndarray
    inertia_factor: np.ndarray


def contact_count(contacts: Contacts) -> int:
    """Number of contacts k."""
    return int(contacts.kind.shape[0])


def contact_labels(entries: Sequence[Mapping[str, Any]]) -> list[str]:
    """The record's column names of the contact forces: "contact[k] frame x|y|z" (3 k)."""
    return [f"contact[{k}] {entry['frame']} {axis}"
            for k, entry in enumerate(entries) for axis in "xyz"]


def no_contacts() -> Contacts:
    """No contact: the plant of every scenario without `[[contact]]`."""
    return make_contacts([], np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))


# --- configuration ----------------------------------------------------------------------------

_COMMON: dict[str, Field] = {
    "kind": Field("str", "plane", choices=CONTACT_KINDS),
    "frame": Field("str"),
    "point": Field("floats", [0.0, 0.0, 0.0], "m", length=3),
    "normal": Field("floats", [0.0, 0.0, 1.0], "", length=3),
    "stiffness": positive("N/m", 1.0e5),
    "damping": nonnegative("s/m", 1.0),
    "slip_velocity": positive("m/s", 0.01),
}
_SCHEMAS: dict[str, dict[str, Field]] = {
    "plane": {**_COMMON, "friction": nonnegative("", 0.8)},
    "soil": {
        **_COMMON,
        "width": positive("m", 1.0),
        "density": positive("kg/m^3", 1600.0),
        "cohesion": nonnegative("Pa", 5.0e3),
        "weight_factor": nonnegative("", 5.0),
        "cohesion_factor": nonnegative("", 7.0),
        "inertia_factor": nonnegative("", 1.0),
    },
}


class ContactKinds:
    """The config schema of each contact kind (a `Tagged` schema's registry)."""

    def names(self) -> list[str]:
        """The kinds, in code order."""
        return list(CONTACT_KINDS)

    def schema(self, name: Any) -> dict[str, Field]:
        """The fields of one `[[contact]]` entry of kind `name`."""
        if name not in _SCHEMAS:
            close = closest_name(str(name), CONTACT_KINDS)
            hint = f"; did you mean {close!r}?" if close else ""
            raise RegistryError(
                f"unknown contact kind {name!r}; kinds: {', '.join(CONTACT_KINDS)}{hint}"
            )
        return _SCHEMAS[name]


contact_kinds = ContactKinds()


def check_contact_frames(
    entries: Sequence[Mapping[str, Any]], frames: Sequence[str], source: str
) -> None:
    """Every `[[contact]]` entry names a frame of the robot.

    Raises:
        ConfigError: One line naming the file, the entry, the frame and the frames that exist.
    """
    for k, entry in enumerate(entries):
        if entry["frame"] not in frames:
            close = closest_name(entry["frame"], frames)
            hint = f"; did you mean {close!r}?" if close else ""
            raise ConfigError(
                f"{source}: contact[{k}].frame = {entry['frame']!r} is not a frame of the robot; "
                f"frames: {', '.join(frames)}{hint}"
            )


def _unit_normal(entry: Mapping[str, Any], k: int) -> np.ndarray:
    normal = np.asarray(entry["normal"], dtype=float)
    norm = float(np.linalg.norm(normal))
    if norm == 0.0:
        raise ConfigError(f"contact[{k}].normal = {entry['normal']!r} must not be zero")
    return normal / norm


def make_contacts(
    entries: Sequence[Mapping[str, Any]], frame: np.ndarray, model_frame: np.ndarray
) -> Contacts:
    """Resolved `[[contact]]` entries as `Contacts` (frames resolved by the plant builder)."""
    k = len(entries)

    def column(name: str) -> np.ndarray:
        return np.array([float(e.get(name, 0.0)) for e in entries], dtype=float).reshape(k)

    density = column("density")
    return Contacts(
        kind=np.array([CONTACT_KINDS.index(e["kind"]) for e in entries], dtype=np.int64),
        frame=np.asarray(frame, dtype=np.int64).reshape(k),
        model_frame=np.asarray(model_frame, dtype=np.int64).reshape(k),
        point=np.array([e["point"] for e in entries], dtype=float).reshape(k, 3),
        normal=np.array([_unit_normal(e, i) for i, e in enumerate(entries)]).reshape(k, 3),
        stiffness=column("stiffness"), damping=column("damping"), friction=column("friction"),
        slip_velocity=column("slip_velocity"), width=column("width"),
        unit_weight=density * STANDARD_GRAVITY, cohesion=column("cohesion"), density=density,
        weight_factor=column("weight_factor"), cohesion_factor=column("cohesion_factor"),
        inertia_factor=column("inertia_factor"),
    )


# --- the force law (traced) -------------------------------------------------------------------


@per_sample
def contact_force(
    contacts: Contacts, c: int, position: np.ndarray, jacobian: np.ndarray, v: np.ndarray,
    out: np.ndarray,
) -> None:
    """World-frame force F (3,) [N] of contact c on its frame, written into out.

    Args:
        contacts: The plant's contacts.
        c: Which contact.
        position: World position p of the contact frame's origin (3,) [m].
        jacobian: Its linear Jacobian J_p (3, n) [m/rad].
        v: Joint velocities (n,) [rad/s].
        out: The force (3,) [N].
    """
    vx = vy = vz = 0.0  # v_p = J_p v (3,) [m/s]
    for j in range(v.shape[0]):
        vx += jacobian[0, j] * v[j]
        vy += jacobian[1, j] * v[j]
        vz += jacobian[2, j] * v[j]
    velocity = (vx, vy, vz)
    normal = contacts.normal
    gap = ((position[0] - contacts.point[c, 0]) * normal[c, 0]
           + (position[1] - contacts.point[c, 1]) * normal[c, 1]
           + (position[2] - contacts.point[c, 2]) * normal[c, 2])
    normal_speed = (velocity[0] * normal[c, 0] + velocity[1] * normal[c, 1]
                    + velocity[2] * normal[c, 2])
    depth = select(gap < 0.0, 0.0 - gap, 0.0)
    push = contacts.stiffness[c] * depth * (1.0 - contacts.damping[c] * normal_speed)
    support = select(push > 0.0, push, 0.0)  # Hunt-Crossley, never pulling
    slip2 = contacts.slip_velocity[c] * contacts.slip_velocity[c]
    if contacts.kind[c] == KIND_SOIL:  # structure: decided while tracing
        speed2 = velocity[0] * velocity[0] + velocity[1] * velocity[1] + velocity[2] * velocity[2]
        resistance = contacts.width[c] * depth * (
            contacts.unit_weight[c] * depth * contacts.weight_factor[c]
            + contacts.cohesion[c] * contacts.cohesion_factor[c]
            + contacts.density[c] * speed2 * contacts.inertia_factor[c]
        )
        scale = resistance / np.sqrt(speed2 + slip2)
        for k in range(3):
            out[k] = support * normal[c, k] - scale * velocity[k]
        return
    tangential = (velocity[0] - normal_speed * normal[c, 0],
                  velocity[1] - normal_speed * normal[c, 1],
                  velocity[2] - normal_speed * normal[c, 2])
    slip = np.sqrt(tangential[0] * tangential[0] + tangential[1] * tangential[1]
                   + tangential[2] * tangential[2] + slip2)
    scale = contacts.friction[c] * support / slip
    for k in range(3):
        out[k] = support * normal[c, k] - scale * tangential[k]

