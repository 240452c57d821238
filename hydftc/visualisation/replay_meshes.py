"""HyQ meshes for the replay of the reduced HyQ leg (example-robot-data's ``hyq_description``).

example-robot-data ships IIT's HyQ meshes (``meshes/leg/hipassembly.dae``, ``upperleg.dae``,
``lowerleg.dae``), drawn in the frames of its URDF, which differ from those of
``robots/hyq_leg.urdf``. Each mesh therefore gets one fixed transform into our link frame,
derived from the geometry of both legs (hyq_leg_reference; docs/assumptions.md A40):

* upper and lower leg: in example-robot-data a link runs along its +x axis from its joint (knee
  at x = 0.35 m, foot at x = 0.346 m) and turns about +z; ours runs along -z (knee at
  z = -0.35 m) and turns about +y. The hind legs' joint ranges there (hfe -70..+50 deg, kfe
  +20..+140 deg) are ours, so the angle has the same sign: their z is our +y, their x our -z,
  hence their y = z x x is our -x. No translation: both frames sit on the joint axis.
* hip assembly: the HFE axis sits 0.08 m along its +x from the HAA axis (ours: 0.08 m below the
  base, -z), and the hip-cylinder housing extends 0.35 m along its +z, which is the line from
  the hip to the hip cylinder's base pivot (ours: +x, 0.32 m). Hence their x is our -z, their
  z our +x, and their y = z x x our +y.

The URDF keeps its primitives (other tools read them); the replay draws these meshes instead of
the primitives of the links named here, and primitives for any other robot or link.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path
from typing import NamedTuple

import numpy as np

#: Where the HyQ meshes are inside the installed example-robot-data distribution.
HYQ_MESHES = "cmeel.prefix/share/example-robot-data/robots/hyq_description/meshes/leg"
#: Colour of the HyQ meshes (0xRRGGBB): IIT's light aluminium grey.
MESH_COLOR = 0xb8bcc4


def _frame(x: tuple, y: tuple, z: tuple) -> np.ndarray:
    """Homogeneous transform (4, 4) whose columns are the mesh axes in our link frame."""
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, y, z])
    return pose


#: Mesh frame -> our link frame, upper and lower leg (see the module docstring).
LINK_FROM_HYQ_LEG = _frame((0, 0, -1), (-1, 0, 0), (0, 1, 0))
#: Mesh frame -> our hip assembly (base) frame.
BASE_FROM_HYQ_HIP = _frame((0, 0, -1), (0, 1, 0), (1, 0, 0))


class Skin(NamedTuple):
    """One mesh drawn in place of a link's primitives.

    Attributes:
        link: Link name in our URDF.
        mesh: Mesh file name in `HYQ_MESHES`.
        transform: Mesh frame -> link frame (4, 4).
    """

    link: str
    mesh: str
    transform: np.ndarray


#: Robot name (``<robot name=...>``) -> the meshes of its links.
SKINS = {
    "hyq_leg": (
        Skin("hip_assembly", "hipassembly.dae", BASE_FROM_HYQ_HIP),
        Skin("upper_leg", "upperleg.dae", LINK_FROM_HYQ_LEG),
        Skin("lower_leg", "lowerleg.dae", LINK_FROM_HYQ_LEG),
    ),
}


def mesh_directory() -> Path | None:
    """The HyQ mesh folder of the installed example-robot-data, or None if absent."""
    try:
        folder = Path(str(importlib.metadata.distribution("example-robot-data").locate_file(
            HYQ_MESHES)))
    except importlib.metadata.PackageNotFoundError:
        return None
    return folder if folder.is_dir() else None


def skins(robot_name: str) -> tuple[Skin, ...]:
    """The meshes to draw for `robot_name` whose files are installed (empty: primitives)."""
    folder = mesh_directory()
    if folder is None:
        return ()
    return tuple(s for s in SKINS.get(robot_name, ()) if (folder / s.mesh).is_file())
