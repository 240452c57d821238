"""Meshcat replay of a run: the robot, its cylinders and the foot paths, animated in a browser.

The scene holds

* every link's visual geometry from the URDF (Pinocchio visual model: boxes, cylinders,
  spheres, capsules and STL / OBJ / DAE meshes), moved with its joint;
* every hydraulic cylinder drawn between its pivots as a barrel (fixed part, from the base pin,
  `BARREL_FRACTION` of the retracted pin-to-pin length) and a rod (sliding part, from the rod
  pin back into the barrel), both along the pin-to-pin line of each frame. The barrel is
  coloured either by the chamber pressure difference P1 - P2 on a diverging colour map
  (``color_by="pressure"``, scaled to +-the run's largest |P1 - P2| unless a scale is given)
  or by the fault state (``color_by="fault"``: red while the true leakage is > 0, amber while
  only the controller's switching term is set, grey otherwise);
* the end-effector path of the run (forward kinematics of q) beside the reference path (of q_d),
  and a translucent marker at the reference position.

The animation is meshcat's ``Animation``: record rows are subsampled to ``fps`` frames per
simulated second, and the clip plays ``speed`` times real time (meshcat's timeline controls
pause, scrub and change the time scale).

Two ways to show it:

* live: :func:`replay` starts a local meshcat server (a ZeroMQ + web server subprocess), prints
  its URL and returns the Visualizer; :func:`close` stops the server;
* static: :func:`export_html` writes ONE standalone HTML file (meshcat's JavaScript and the
  scene commands inlined) that plays offline; :func:`notebook_replay` shows it inline in
  Jupyter. Static scenes are built in-process by :class:`StaticWindow`, which records the
  commands exactly as meshcat's server does (same scene tree, same encoding), so no server
  process is needed.

A static page is made to be shared, and what it shows (robot and actuator names, labels,
controller names) comes from robot files and records written by others: every string enters the
page through :func:`html_text` (HTML text and attributes) or :func:`script_json` (data inside a
``<script>``), so none can end an element or run as script. The scene commands are base64.

Command line (registered by :func:`add_replay_command`)::

    hydftc replay RECORD... [--html OUT.html] [--speed X] [--fps N] [--color-by pressure|fault]
                  [--layout side|overlay] [--host ADDRESS] [--open]
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.animation import Animation
from meshcat.servers.tree import SceneTree, find_node, walk

from hydftc.core.atomic import write_atomic
from hydftc.core.errors import ConfigError
from hydftc.faults import fault_actuators
from hydftc.model.annotations import ActuatorSpec
from hydftc.model.linkage import FourBar, four_bar_pin, plane_basis
from hydftc.model.robot import Robot, load_robot
from hydftc.model.tree import joint_kind_and_axis
from hydftc.simulation.trace import Trace, allocate_trace
from hydftc.visualisation.meshcat_server import LOOPBACK, start_server
from hydftc.visualisation.replay_meshes import MESH_COLOR, mesh_directory, skins

DEFAULT_FPS = 30
"""Animation frames per simulated second [1/s]."""
MAX_FPS = 240
"""Highest accepted frame rate [1/s] (finer than any screen refresh)."""
DEFAULT_SPEED = 1.0
"""Playback speed: simulated seconds per real second [-]."""
COLOR_MODES = ("pressure", "fault")
"""What the cylinder barrels' colour shows."""
PRESSURE_COLORMAP = "coolwarm"
"""Matplotlib diverging colour map of P1 - P2 (blue: P2 > P1, red: P1 > P2)."""
PRESSURE_BINS = 9
"""Colours the pressure map is quantised to (odd, so that P1 = P2 gets the neutral colour)."""
#: A switching-term sample at or above this value counts as set [-] (as in hydftc.analysis.metrics).
SWITCH_ON = 0.5
FAULT_COLORS = (0x9a9a9a, 0xe41a1c, 0xffa500)
"""Fault-state colours: healthy (grey), leaking (red), switch set without leakage (amber)."""
BARREL_FRACTION = 0.5
"""Barrel length / retracted pin-to-pin length [-] (drawing only)."""
BARREL_RADIUS_FACTOR = 1.5
"""Barrel outer radius / bore radius [-] (drawing only: a wall of half the bore radius)."""
ROD_OVERLAP = 0.01
"""Rod length inside the barrel at full extension [m] (drawing only)."""
ROTARY_RADIUS = 0.035  # [m] drawn size of a rotary actuator's housing (drawing only)
ROTARY_WIDTH = 0.03  # [m] its width along the joint axis
BASE_OPACITY = 0.5
"""Opacity of the fixed base's visuals, so that pivots and cylinders inside it show [-]."""
ROD_COLOR = 0xd8d8d8
LINKAGE_COLOR = 0x707070  # rocker and coupler of a four-bar (drawn as thick as the rod)
LINKAGE_BARS = ("rocker", "coupler")
"""The bars of a four-bar drawn besides its cylinder: A -> D and C -> D."""
ACTUAL_PATH_COLOR = 0xff7f0e
REFERENCE_PATH_COLOR = 0x2ca02c
TARGET_RADIUS = 0.015
#: Drawn length of the largest contact force of a run [m], and the arrow's shaft radius and head
#: (drawing only).
FORCE_ARROW_LENGTH = 0.25
FORCE_ARROW_RADIUS = 0.006
FORCE_ARROW_HEAD = 0.03
FORCE_ARROW_COLOR = 0xd62728
"""Radius of the reference-position marker [m]."""
TARGET_OPACITY = 0.5
CAMERA_DISTANCE = 1.5
"""Camera distance from the robot's centre [m] for the default side view (the HyQ leg, its
hip housing included, fills about two thirds of an 800 x 600 view)."""
CAMERA_DIRECTION = (0.25, -1.0, 0.25)
"""Direction from the robot's centre to the camera (world frame; -y looks at the x-z plane)."""
NOTEBOOK_HEIGHT = 400
"""Height of the inline notebook view [px]."""
LAYOUTS = ("side", "overlay")
"""How several runs are placed: side by side along x, or in one place."""
SIDE_SPACING = 1.0
"""Distance between runs side by side [m] (drawing only: the leg reaches about 0.8 m in x)."""
REFERENCE_REACH = 0.8
"""Extent of the drawing [m] for which `CAMERA_DISTANCE` and `SIDE_SPACING` are set (the HyQ
leg's, about 0.8 m); a larger robot scales both (`view_scale`)."""
GROUND_CLEARANCE = 0.05
"""Height of the lowest point a run reaches above meshcat's ground grid (z = 0) [m]."""
FAULT_LABELS = ("healthy", "leaking", "detected, no leak")
"""Overlay text of the fault states 0, 1, 2 (colours `FAULT_COLORS`)."""
HOST_ENV_WARNING = (
    "the replay server listens on {host}: anyone who can reach this machine on that address "
    "can open it; use the default 127.0.0.1 unless you need otherwise"
)

_MESH_LOADERS = {
    ".stl": mg.StlMeshGeometry,
    ".obj": mg.ObjMeshGeometry,
    ".dae": mg.DaeMeshGeometry,
}
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
"""Rotation by +90 deg about x: meshcat (three.js) cylinders lie along y, URDF ones along z."""

_HTML = """<!DOCTYPE html>
<html>
    <head> <meta charset=utf-8> <title>{title}</title> </head>
    <body>
        <div id="meshcat-pane">
        </div>
        <script>
            {mainminjs}
        </script>
        <script>
            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
            {commands}
        </script>
        {overlay}
         <style>
            body {{margin: 0; }}
            #meshcat-pane {{
                width: 100vw;
                height: 100vh;
                overflow: hidden;
            }}
        </style>
        <script id="embedded-json"></script>
    </body>
</html>
"""
"""meshcat 0.3.2's static page (meshcat/servers/zmqserver.py, ``get_scene``)."""


# --------------------------------------------------------------------------- static scenes
def html_text(text: object) -> str:
    """`text` as HTML text or a quoted attribute value: ``& < > " '`` as character references.

    Every string a replay page shows as HTML goes through here (see also `script_json`).
    """
    return html.escape(str(text), quote=True)


_SCRIPT_UNSAFE = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028",
                  "\u2029": "\\u2029"}
"""What JSON may hold but a ``<script>`` element may not: ``</script>`` or ``<!--`` would end or
change the element, U+2028 / U+2029 end a line in older JavaScript; each as its \\u escape."""


def script_json(value: Any) -> str:
    r"""`value` as JSON that can stand inside a ``<script>`` element as a JavaScript literal.

    The JSON of `json.dumps` with ``<``, ``>``, ``&``, U+2028 and U+2029 written as ``\u``
    escapes, the same string to a JSON or JavaScript parser. Every value a replay page's
    scripts read goes through here (see also `html_text`).
    """
    text = json.dumps(value)
    for unsafe, escape in _SCRIPT_UNSAFE.items():
        text = text.replace(unsafe, escape)
    return text


def _create_command(data: bytes) -> str:
    """One scene command as JavaScript, encoded as meshcat's server encodes it."""
    return (
        '\nfetch("data:application/octet-binary;base64,{}")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
    ).format(base64.b64encode(data).decode("utf-8"))


class StaticWindow:
    """An in-process stand-in for meshcat's ``ViewerWindow`` that records the scene.

    It keeps the scene tree the way meshcat's ZeroMQ server does (last object, transform and
    animation per path, properties in order) and returns the same standalone HTML from
    :meth:`get_scene`, so ``meshcat.Visualizer(window=StaticWindow())`` supports everything a
    static export needs (``static_html``, ``render_static``) without starting a server.
    """

    web_url = None

    def __init__(self, title: str = "hydftc replay") -> None:
        self.title = title
        self.tree = SceneTree()
        self.overlay = ""  # HTML shown over the scene (see `overlay_html`)

    def send(self, command: Any) -> None:
        """Record one meshcat command (``SetObject``, ``SetTransform``, ...)."""
        data = command.lower()
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data)
        if kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        else:
            raise ConfigError(f"StaticWindow cannot record meshcat command {kind!r}")

    def commands(self) -> list[bytes]:
        """The encoded scene commands in the order a browser replays them."""
        out = []
        for node in walk(self.tree):
            out += [node.object] if node.object is not None else []
            out += node.properties
            out += [node.transform] if node.transform is not None else []
            out += [node.animation] if node.animation is not None else []
        return out

    def get_scene(self) -> str:
        """The standalone HTML page: meshcat's JavaScript and the scene commands inlined."""
        viewer_js = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
        commands = "".join(_create_command(c) for c in self.commands())
        return _HTML.format(
            title=html_text(self.title), mainminjs=viewer_js.read_text(encoding="utf-8"),
            commands=commands, overlay=self.overlay,
        )


def static_visualizer(title: str = "hydftc replay") -> meshcat.Visualizer:
    """A Visualizer that records into a :class:`StaticWindow` (no server, no process)."""
    return meshcat.Visualizer(window=StaticWindow(title))


def close(vis: meshcat.Visualizer) -> None:
    """Stop the meshcat server a live Visualizer started (meshcat 0.3.2 has no working close).

    Does nothing for a static Visualizer or one connected to a server it did not start.
    """
    window = vis.window
    socket = getattr(window, "zmq_socket", None)
    if socket is not None:
        socket.close(linger=0)
    proc = getattr(window, "server_proc", None)
    if proc is not None and proc.poll() is None:
        proc.kill()
        proc.wait()
    for stream in (getattr(proc, "stdout", None), getattr(proc, "stderr", None)):
        if stream is not None:
            stream.close()


# --------------------------------------------------------------------------- sampling
class ReplayData(NamedTuple):
    """What the animation shows, one row per frame.

    Attributes:
        time: Simulated time of each frame (F,) [s].
        position: Joint positions q (F, n) [rad].
        desired: Desired positions q_d (F, n) [rad].
        pressure_difference: P1 - P2 per actuator (F, n) [Pa].
        fault_state: 0 healthy, 1 under fault, 2 switch set without a fault (F, n).
        contact_force: World-frame force of each contact (F, 3 k) [N] (none: no column).
    """

    time: np.ndarray
    position: np.ndarray
    desired: np.ndarray
    pressure_difference: np.ndarray
    fault_state: np.ndarray
    contact_force: np.ndarray | None = None


def frame_rows(time: np.ndarray, fps: int) -> np.ndarray:
    """Indices of the record rows nearest to the frame times t0 + k / fps.

    Args:
        time: Record times (R,) [s], increasing; NaN rows (never written) are ignored.
        fps: Frames per simulated second [1/s].

    Returns:
        Row indices (F,), F = floor((t_end - t0) fps) + 1.
    """
    valid = int(np.count_nonzero(np.isfinite(time)))
    if valid == 0:
        raise ConfigError("the trace holds no recorded row (time is empty or all NaN)")
    t = time[:valid]
    frames = t[0] + np.arange(math.floor((t[-1] - t[0]) * fps + 1e-9) + 1) / fps  # (F,)
    right = np.clip(np.searchsorted(t, frames), 1, max(valid - 1, 1))
    left = right - 1
    nearest = np.where(np.abs(t[right] - frames) < np.abs(frames - t[left]), right, left)
    return np.clip(nearest, 0, valid - 1)


def fault_state(
    trace: Trace, rows: np.ndarray, concerns: np.ndarray | None = None
) -> np.ndarray:
    """Fault state per frame and actuator (F, n): 0 healthy, 1 under fault, 2 switch only.

    "Under fault": a fault concerning the actuator (`concerns` (faults, n), see
    `hydftc.faults.fault_actuators`: its cylinder, its supply or its sensors) has a non-zero
    true value; without `concerns`, the true internal leakage is > 0.
    """
    if concerns is None or trace.fault_value.shape[1] != concerns.shape[0]:
        faulty = np.nan_to_num(trace.leakage_true[rows]) > 0.0
    else:
        active = np.nan_to_num(trace.fault_value[rows]) != 0.0  # (F, faults)
        faulty = (active.astype(int) @ concerns.astype(int)) > 0
    switch = np.nan_to_num(trace.switch[rows]) >= SWITCH_ON
    return np.where(faulty, 1, np.where(switch, 2, 0))


def replay_data(
    trace: Trace, fps: int = DEFAULT_FPS, concerns: np.ndarray | None = None
) -> ReplayData:
    """Subsample a trace to animation frames (see :func:`frame_rows`); `concerns`: `fault_state`."""
    rows = frame_rows(trace.time, fps)
    return ReplayData(
        time=trace.time[rows] - trace.time[rows[0]],
        position=trace.position[rows],
        desired=trace.desired[rows],
        pressure_difference=trace.pressure_cap[rows] - trace.pressure_rod[rows],
        fault_state=fault_state(trace, rows, concerns),
        contact_force=trace.contact_force[rows],
    )


def pressure_bins(
    difference: np.ndarray, scale: float | np.ndarray, bins: int = PRESSURE_BINS
) -> np.ndarray:
    """Colour index of P1 - P2 on a map of `bins` colours spanning [-scale, +scale].

    Args:
        difference: P1 - P2 (F, n) [Pa].
        scale: Pressure difference at either end of the map [Pa] (scalar or (n,)).
        bins: Number of colours.

    Returns:
        Indices in [0, bins) (F, n); bins // 2 is P1 = P2; NaN maps to the neutral colour.
    """
    x = np.clip(np.nan_to_num(difference) / scale, -1.0, 1.0)  # (F, n)
    return np.rint(0.5 * (x + 1.0) * (bins - 1)).astype(int)


def pressure_colors(bins: int = PRESSURE_BINS) -> list[int]:
    """The quantised diverging colour map as 0xRRGGBB integers, from -scale to +scale."""
    import matplotlib

    cmap = matplotlib.colormaps[PRESSURE_COLORMAP]
    return [_hex(cmap(k / (bins - 1))[:3]) for k in range(bins)]


def _hex(rgb: Sequence[float]) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


# --------------------------------------------------------------------------- geometry
class CylinderDrawing(NamedTuple):
    """How one hydraulic cylinder is drawn.

    Attributes:
        name: Actuator name.
        actuator: Index of its valve, the column of its signals.
        base_frame: Pinocchio frame id of the base pin.
        rod_frame: Pinocchio frame id of the rod pin.
        barrel_length: Barrel length from the base pin [m].
        barrel_radius: Barrel outer radius [m].
        rod_length: Rod length from the rod pin [m].
        rod_radius: Rod radius [m].
    """

    name: str
    actuator: int
    base_frame: int
    rod_frame: int
    barrel_length: float
    barrel_radius: float
    rod_length: float
    rod_radius: float


def valve_column(robot: Robot, spec: ActuatorSpec) -> int:
    """The column of a cylinder's signals: its valve's (`Robot.valve_groups`; not its joint's)."""
    return robot.valve_groups.valve_of[robot.all_actuators.index(spec)]


def _cylinder_drawing(robot: Robot, spec: ActuatorSpec, rod_frame: int) -> CylinderDrawing:
    """Barrel and rod dimensions of one cylinder (bore and rod set)."""
    bore, rod_diameter = float(spec.bore or 0.0), float(spec.rod or 0.0)
    barrel = BARREL_FRACTION * spec.retracted_length
    extended = spec.retracted_length + spec.stroke
    rod = min(extended - barrel + ROD_OVERLAP, spec.retracted_length)
    return CylinderDrawing(
        spec.name, valve_column(robot, spec), robot.model.getFrameId(spec.base_frame), rod_frame,
        barrel,
        BARREL_RADIUS_FACTOR * bore / 2.0, rod, rod_diameter / 2.0,
    )


def cylinder_drawings(robot: Robot) -> list[CylinderDrawing]:
    """Barrel and rod dimensions of every cylinder actuator on its pins' frames.

    A cylinder driving its joint through a four-bar is in `linkage_drawings` (its rod pin is
    the linkage's, not a frame); see also `rotary_drawings`.
    """
    return [_cylinder_drawing(robot, spec, robot.model.getFrameId(spec.rod_frame))
            for spec in robot.all_actuators  # both cylinders of a valve group (twin cylinders)
            if spec.kind == "cylinder" and spec.linkage is None and spec.rod_frame is not None]


class LinkageDrawing(NamedTuple):
    """How one cylinder driving its joint through a four-bar is drawn: cylinder, rocker, coupler.

    Attributes:
        name: Actuator name.
        actuator: Index of its valve, the column of its signals.
        cylinder: Its barrel and rod (``rod_frame`` -1: the rod pin D is the linkage's).
        ground_frame: Pinocchio frame id of the rocker's ground pivot A (parent body).
        output_frame: Pinocchio frame id of the coupler's pivot C (child body).
        joint_id: Pinocchio id of the driven joint.
        plane: The linkage plane's basis e1, e2 in the joint frame (2, 3) [-]
            (`hydftc.model.linkage.plane_basis`).
        four_bar: The four-bar (`hydftc.model.linkage.FourBar`).
        constants: Its constants (LINKAGE_SIZE,) (`FourBar.vector`).
    """

    name: str
    actuator: int
    cylinder: CylinderDrawing
    ground_frame: int
    output_frame: int
    joint_id: int
    plane: np.ndarray
    four_bar: FourBar
    constants: np.ndarray


def linkage_drawings(robot: Robot) -> list[LinkageDrawing]:
    """The cylinder and the two bars of every four-bar linkage (KIND_LINKAGE actuators)."""
    out = []
    model = robot.model
    for spec, bar in zip(robot.all_actuators, robot.four_bars, strict=True):
        if bar is None or spec.linkage is None:
            continue
        joint_id = model.getJointId(robot.joint_names[spec.joint_index])
        axis = joint_kind_and_axis(model, joint_id)[1]  # revolute (checked at load)
        out.append(LinkageDrawing(
            spec.name, valve_column(robot, spec), _cylinder_drawing(robot, spec, -1),
            model.getFrameId(spec.linkage.ground), model.getFrameId(spec.linkage.output),
            joint_id, np.array(plane_basis(axis)), bar, bar.vector(),
        ))
    return out


def linkage_pins(drawing: LinkageDrawing, model: pin.Model, data: pin.Data, q: float
                 ) -> np.ndarray:
    """World positions of a four-bar's pins A, E, C, D (4, 3) [m] at joint angle q [rad].

    A, E and C are their frames' (``data`` must hold the frame placements of the pose); D, the
    pin joining rocker and coupler, is the closed form `four_bar_pin` in the linkage plane,
    placed from A along the plane's axes in the joint's parent-side frame.
    """
    pins = np.empty((4, 3))  # (4, 3) [m]
    for k, frame in enumerate((drawing.ground_frame, drawing.cylinder.base_frame,
                               drawing.output_frame)):
        pins[k] = data.oMf[frame].translation
    parent = data.oMi[model.parents[drawing.joint_id]] * model.jointPlacements[drawing.joint_id]
    dx, dy = four_bar_pin(q, drawing.constants)[:2]  # [m] in the plane, joint at the origin
    ax, ay = drawing.four_bar.ground  # [m]
    offset = (dx - ax) * drawing.plane[0] + (dy - ay) * drawing.plane[1]  # (3,) D - A [m]
    pins[3] = pins[0] + parent.rotation @ offset
    return pins


class RotaryDrawing(NamedTuple):
    """How one rotary actuator is drawn: a housing disc on its joint's axis.

    Attributes:
        name: Actuator name.
        actuator: Index of its valve, the column of its signals.
        joint_id: Pinocchio joint id.
        placement: Pose of the disc in the joint frame (4, 4), its y axis on the joint axis.
    """

    name: str
    actuator: int
    joint_id: int
    placement: np.ndarray


def rotary_drawings(robot: Robot) -> list[RotaryDrawing]:
    """The housing disc of every rotary actuator (revolute joints only)."""
    out = []
    for spec in robot.all_actuators:
        if spec.kind not in ("rotary", "motor"):
            continue
        joint_id = robot.model.getJointId(robot.joint_names[spec.joint_index])
        axis = joint_kind_and_axis(robot.model, joint_id)[1]  # revolute (checked at load)
        placement = np.eye(4)
        placement[:3, :3] = _align_y(axis)
        out.append(RotaryDrawing(spec.name, valve_column(robot, spec), joint_id, placement))
    return out


def _align_y(direction: np.ndarray) -> np.ndarray:
    """A rotation (3, 3) taking the y axis onto the unit vector `direction` (3,)."""
    y = np.array([0.0, 1.0, 0.0])
    axis = np.cross(y, direction)
    s, c = np.linalg.norm(axis), float(y @ direction)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def segment_transform(start: np.ndarray, direction: np.ndarray, length: float) -> np.ndarray:
    """Pose (4, 4) of a meshcat cylinder (along y, centred) spanning start -> start + L e."""
    pose = np.eye(4)
    pose[:3, :3] = _align_y(direction)
    pose[:3, 3] = start + 0.5 * length * direction
    return pose


def _visual_geometry(obj: Any) -> tuple[Any, np.ndarray]:
    """Meshcat geometry of one Pinocchio visual object and its local offset (4, 4)."""
    shape = obj.geometry
    kind = type(shape).__name__
    mesh_path = Path(obj.meshPath) if getattr(obj, "meshPath", "") else None
    if mesh_path is not None and mesh_path.suffix.lower() in _MESH_LOADERS:
        scale = np.eye(4)
        scale[:3, :3] = np.diag(np.asarray(obj.meshScale, dtype=float))
        return _MESH_LOADERS[mesh_path.suffix.lower()].from_file(str(mesh_path)), scale
    if kind == "Box":
        return mg.Box(2.0 * np.asarray(shape.halfSide, dtype=float)), np.eye(4)
    if kind == "Sphere":
        return mg.Sphere(float(shape.radius)), np.eye(4)
    if kind == "Cylinder":
        return mg.Cylinder(2.0 * float(shape.halfLength), float(shape.radius)), _Y_TO_Z
    if kind == "Capsule":  # drawn as its cylinder part with spherical caps' length included
        length = 2.0 * float(shape.halfLength) + 2.0 * float(shape.radius)
        return mg.Cylinder(length, float(shape.radius)), _Y_TO_Z
    raise ConfigError(
        f"visual '{obj.name}': geometry {kind} cannot be drawn; supported: Box, Sphere, "
        f"Cylinder, Capsule and meshes {', '.join(sorted(_MESH_LOADERS))}"
    )


def _material(rgba: Sequence[float], opacity: float = 1.0) -> mg.MeshPhongMaterial:
    return mg.MeshPhongMaterial(color=_hex(rgba), opacity=opacity * float(rgba[3]))


def view_scale(drawn: Sequence[Drawn]) -> float:
    """How much larger than the HyQ leg's view a view of `drawn` must be [-].

    1, or the largest extent of a run's drawing over `REFERENCE_REACH`: the camera distance and
    the runs' spacing scale with it, so that an 8 m excavator is seen from outside, as the leg.
    """
    extent = max(float(np.ptp(d.reach, axis=0).max()) for d in drawn)
    return max(1.0, extent / REFERENCE_REACH)


def set_side_camera(vis: meshcat.Visualizer, target: Sequence[float], zoom: float = 1.0) -> None:
    """Point meshcat's default camera at `target` (3,) [m] from `CAMERA_DIRECTION`.

    `zoom` scales `CAMERA_DISTANCE` (more runs side by side need a wider view) [-].
    """
    direction = np.asarray(CAMERA_DIRECTION, dtype=float)
    offset = zoom * CAMERA_DISTANCE * direction / np.linalg.norm(direction)  # world frame (3,)
    pose = np.eye(4)
    pose[:3, 3] = target
    vis["/Cameras/default"].set_transform(pose)
    # The camera's "rotated" node turns three.js' y-up into meshcat's z-up: (x, y, z) -> (x, z, -y).
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
    )


# --------------------------------------------------------------------------- scene + animation
def _check_settings(fps: int, speed: float, color_by: str) -> None:
    if isinstance(fps, bool) or not isinstance(fps, int | np.integer) or not 1 <= fps <= MAX_FPS:
        raise ConfigError(f"replay fps = {fps!r} must be an integer in [1, {MAX_FPS}] [1/s]")
    if not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
        raise ConfigError(f"replay speed = {speed!r} must be a finite number > 0 [-]")
    if color_by not in COLOR_MODES:
        raise ConfigError(
            f"replay color_by = {color_by!r} is not one of {', '.join(map(repr, COLOR_MODES))}"
        )


def _robot_of(config: Mapping[str, Any], robot: Robot | None) -> Robot:
    return robot if robot is not None else load_robot(config["robot"]["urdf"])


class Shown(NamedTuple):
    """One run in a replay.

    Attributes:
        label: Its name on screen (the controller, or the record file).
        trace: Its recorded signals.
        config: Its resolved configuration (``robot.urdf``), or {} with `robot` given.
        robot: The loaded robot, if at hand (else loaded from ``config``).
    """

    label: str
    trace: Trace
    config: Mapping[str, Any]
    robot: Robot | None = None


class Drawn(NamedTuple):
    """What `_draw_run` put in the scene, for the overlay and the camera."""

    label: str
    data: ReplayData
    actuators: tuple[str, ...]
    reach: np.ndarray  # (P, 3) points the run reaches, run frame [m]


def _draw_links(root: meshcat.Visualizer, robot: Robot) -> None:
    """Every link's visual: example-robot-data's meshes where known, else the URDF's."""
    model = robot.model
    folder = mesh_directory()
    skinned = skins(robot.name) if folder is not None else ()
    skinned_links = {s.link for s in skinned}
    geometry = pin.buildGeomFromUrdf(model, str(robot.path), pin.GeometryType.VISUAL)
    for obj in geometry.geometryObjects:
        if model.frames[obj.parentFrame].name in skinned_links:
            continue
        shape, offset = _visual_geometry(obj)
        joint = obj.parentJoint
        parent = root["base"] if joint == 0 else root["joints"][model.names[joint]]
        node = parent[obj.name]
        node.set_object(shape, _material(obj.meshColor, BASE_OPACITY if joint == 0 else 1.0))
        node.set_transform(obj.placement.homogeneous @ offset)
    mesh_folder = folder if folder is not None else Path()  # no meshes: skinned is empty
    for skin in skinned:
        frame = model.frames[model.getFrameId(skin.link)]
        joint = frame.parentJoint
        parent = root["base"] if joint == 0 else root["joints"][model.names[joint]]
        node = parent[f"mesh_{skin.link}"]
        node.set_object(mg.DaeMeshGeometry.from_file(str(mesh_folder / skin.mesh)),
                        mg.MeshPhongMaterial(color=MESH_COLOR,
                                             opacity=BASE_OPACITY if joint == 0 else 1.0))
        node.set_transform(frame.placement.homogeneous @ skin.transform)


def _draw_run(
    vis: meshcat.Visualizer, anim: Animation, shown: Shown, node: str, palette: list[int],
    colour: np.ndarray, data: ReplayData, robot: Robot,
) -> Drawn:
    """Draw one run under ``hydftc/<node>`` and add its frames to `anim`."""
    model = robot.model
    pdata = model.createData()
    root = vis["hydftc"][node]
    root.delete()
    _draw_links(root, robot)
    cylinders = cylinder_drawings(robot)
    linkages = linkage_drawings(robot)
    rotaries = rotary_drawings(robot)
    bodies: list[tuple[Any, Any]] = [
        (cyl, mg.Cylinder(cyl.barrel_length, cyl.barrel_radius))
        for cyl in [*cylinders, *(link.cylinder for link in linkages)]]
    bodies += [(rot, mg.Cylinder(ROTARY_WIDTH, ROTARY_RADIUS)) for rot in rotaries]
    for drawing, shape in bodies:  # one variant per colour, the current one visible
        barrel = root["actuators"][drawing.name]["barrel"]
        for k, hexcolor in enumerate(palette):
            variant = barrel[f"color{k}"]
            variant.set_object(shape, mg.MeshPhongMaterial(color=hexcolor))
            variant.set_property("visible", bool(colour[0, drawing.actuator] == k))
    for cyl in [*cylinders, *(link.cylinder for link in linkages)]:
        root["actuators"][cyl.name]["rod"].set_object(
            mg.Cylinder(cyl.rod_length, cyl.rod_radius), mg.MeshPhongMaterial(color=ROD_COLOR))
    _draw_bars(root, linkages)

    contact_frames, forces, arrow_scale = _draw_contacts(root, shown, robot, data)
    frame = model.getFrameId(robot.end_effector)
    foot = np.empty((len(data.time), 3))  # (F, 3) [m]
    target = np.empty((len(data.time), 3))  # (F, 3) [m]
    lowest = np.zeros(len(data.time))  # (F,) lowest frame origin [m]
    frames = np.array([f.placement.translation for f in model.frames])  # (K, 3) at q = 0
    for k in range(len(data.time)):
        pin.framesForwardKinematics(model, pdata, robot.configuration(data.desired[k]))
        target[k] = pdata.oMf[frame].translation
        pin.framesForwardKinematics(model, pdata, robot.configuration(data.position[k]))
        foot[k] = pdata.oMf[frame].translation
        lowest[k] = min(placement.translation[2] for placement in pdata.oMf)
        with anim.at_frame(root, k) as f:
            for jid in range(1, model.njoints):
                f["joints"][model.names[jid]].set_transform(pdata.oMi[jid].homogeneous)
            for cyl in cylinders:
                _pose_cylinder(f["actuators"][cyl.name], cyl, pdata.oMf[cyl.base_frame].translation,
                               pdata.oMf[cyl.rod_frame].translation)
            for link in linkages:
                pins = linkage_pins(link, model, pdata, data.position[k][link.actuator])
                _pose_linkage(f["actuators"][link.name], link, pins)
            for rot in rotaries:
                f["actuators"][rot.name]["barrel"].set_transform(
                    pdata.oMi[rot.joint_id].homogeneous @ rot.placement)
            pose = np.eye(4)
            pose[:3, 3] = target[k]
            f["reference_marker"].set_transform(pose)
            for c, fid in enumerate(contact_frames):
                _pose_arrow(f["contacts"][f"contact{c}"], pdata.oMf[fid].translation,
                            forces[k, 3 * c : 3 * c + 3] * arrow_scale)
    _animate_colours(anim, root, [d for d, _ in bodies], colour, len(palette))

    paths = root["paths"]
    paths["actual"].set_object(mg.Line(
        mg.PointsGeometry(foot.T.astype(np.float32)),
        mg.LineBasicMaterial(color=ACTUAL_PATH_COLOR)))
    paths["reference"].set_object(mg.Line(
        mg.PointsGeometry(target.T.astype(np.float32)),
        mg.LineBasicMaterial(color=REFERENCE_PATH_COLOR)))
    root["reference_marker"].set_object(
        mg.Sphere(TARGET_RADIUS),
        mg.MeshPhongMaterial(color=REFERENCE_PATH_COLOR, opacity=TARGET_OPACITY))
    lows = np.zeros((len(lowest), 3))
    lows[:, 2] = lowest
    # paths, lowest frames, and the base's frames (the hip and its cylinder's base pivot)
    fixed = [frames[k] for k, f in enumerate(model.frames) if f.parentJoint == 0]
    reach = np.vstack([foot, target, lows, np.zeros((1, 3)), *fixed])
    actuators = tuple(a.name for a in robot.valve_actuators)
    return Drawn(shown.label, data, actuators, reach)


def _draw_contacts(
    root: meshcat.Visualizer, shown: Shown, robot: Robot, data: ReplayData
) -> tuple[list[int], np.ndarray, float]:
    """An arrow per `[[contact]]` of the run: (frame ids, forces (F, 3 k) [N], m per N).

    The largest force of the run is drawn `FORCE_ARROW_LENGTH` long; a frame without a
    recorded force (NaN) draws no arrow.
    """
    entries = shown.config.get("contact", [])
    if not entries or data.contact_force is None or data.contact_force.shape[1] != 3 * len(entries):
        return [], np.zeros((len(data.time), 0)), 0.0
    forces = np.nan_to_num(data.contact_force)  # (F, 3 k) [N]
    largest = float(np.max(np.linalg.norm(forces.reshape(len(forces), -1, 3), axis=2),
                           initial=0.0))
    for c in range(len(entries)):
        arrow = root["contacts"][f"contact{c}"]
        material = mg.MeshPhongMaterial(color=FORCE_ARROW_COLOR)
        arrow["shaft"].set_object(mg.Cylinder(1.0, FORCE_ARROW_RADIUS), material)
        arrow["head"].set_object(
            mg.Cylinder(FORCE_ARROW_HEAD, 0.0, radiusTop=0.0,
                        radiusBottom=2.5 * FORCE_ARROW_RADIUS), material)
    frames = [robot.model.getFrameId(e["frame"]) for e in entries]
    return frames, forces, FORCE_ARROW_LENGTH / largest if largest > 0.0 else 0.0


def _pose_arrow(node: Any, start: np.ndarray, vector: np.ndarray) -> None:
    """An arrow from `start` along `vector` [m]: the unit-height shaft scaled to |vector|.

    An animation frame keeps a pose's position and rotation only, so the length is the shaft's
    ``scale``; a zero vector shrinks the head to nothing.
    """
    length = float(np.linalg.norm(vector))
    direction = vector / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
    node["shaft"].set_transform(segment_transform(start, direction, length))
    node["shaft"].set_property("scale", "vector3", [1.0, max(length, 1e-6), 1.0])
    head = segment_transform(start + direction * length, direction, FORCE_ARROW_HEAD)
    node["head"].set_transform(head)
    size = 1.0 if length > 0.0 else 1e-6
    node["head"].set_property("scale", "vector3", [size, size, size])


def _draw_bars(root: meshcat.Visualizer, linkages: Sequence[LinkageDrawing]) -> None:
    """The rocker and coupler of every four-bar: bars of their (constant) lengths."""
    for link in linkages:
        for bar, length in zip(LINKAGE_BARS, _bar_lengths(link), strict=True):
            root["actuators"][link.name][bar].set_object(
                mg.Cylinder(length, link.cylinder.rod_radius),
                mg.MeshPhongMaterial(color=LINKAGE_COLOR))


def _bar_lengths(link: LinkageDrawing) -> tuple[float, float]:
    """Rocker |A D| and coupler |C D| [m]."""
    return link.four_bar.rocker, link.four_bar.coupler


def _pose_cylinder(node: Any, cyl: CylinderDrawing, base: np.ndarray, rod: np.ndarray) -> None:
    """Barrel from the base pin, rod from the rod pin, both on the pin-to-pin line (3,) [m]."""
    e = (rod - base) / np.linalg.norm(rod - base)  # (3,)
    node["barrel"].set_transform(segment_transform(base, e, cyl.barrel_length))
    node["rod"].set_transform(segment_transform(rod, -e, cyl.rod_length))


def _pose_linkage(node: Any, link: LinkageDrawing, pins: np.ndarray) -> None:
    """Cylinder E -> D, rocker A -> D and coupler C -> D of one four-bar (pins A, E, C, D)."""
    ground, base, output, joint = pins
    _pose_cylinder(node, link.cylinder, base, joint)
    for bar, start, length in zip(LINKAGE_BARS, (ground, output), _bar_lengths(link),
                                  strict=True):
        node[bar].set_transform(segment_transform(start, (joint - start) / length, length))


def _colours(datas: Sequence[ReplayData], color_by: str, pressure_scale: float | None
             ) -> tuple[list[int], list[np.ndarray], float]:
    """Palette, colour index per run (F, n) and the pressure half-range [Pa] (shared)."""
    if color_by == "fault":
        return list(FAULT_COLORS), [d.fault_state for d in datas], 0.0
    scale = max(_scale(d, pressure_scale) for d in datas)
    return pressure_colors(), [pressure_bins(d.pressure_difference, scale) for d in datas], scale


def replay_runs(
    runs: Sequence[Shown],
    vis: meshcat.Visualizer | None = None,
    *,
    layout: str = "side",
    fps: int = DEFAULT_FPS,
    speed: float = DEFAULT_SPEED,
    color_by: str = "pressure",
    play: bool = True,
    pressure_scale: float | None = None,
) -> meshcat.Visualizer:
    """Draw several runs side by side (or overlaid) and animate them together.

    The scene is lifted so that the lowest point any run reaches sits `GROUND_CLEARANCE`
    above meshcat's ground grid. A static Visualizer also gets the on-screen overlay
    (`overlay_html`: time, each actuator's fault state, the colour legend) and opens the
    player's controls.

    Args:
        runs: The runs, left to right.
        vis: Where to draw (a live or static Visualizer); None: a new static one.
        layout: "side" (`SIDE_SPACING` apart along x) or "overlay" (one place).
        fps: Animation frames per simulated second [1/s].
        speed: Playback speed, simulated seconds per real second [-].
        color_by: "pressure" (P1 - P2 on a diverging map) or "fault" (fault state).
        play: Start playing when the page loads.
        pressure_scale: |P1 - P2| at either end of the colour map [Pa]; None: the largest
            |P1 - P2| of the shown frames over all runs and actuators (so cylinders compare).

    Returns:
        The Visualizer drawn into.

    Raises:
        ConfigError: An invalid setting, no run, or a trace whose joint count is not its
            robot's.
    """
    _check_settings(fps, speed, color_by)
    if layout not in LAYOUTS:
        raise ConfigError(f"replay layout = {layout!r} is not one of {', '.join(LAYOUTS)}")
    if not runs:
        raise ConfigError("replay needs at least one run")
    robots = [_robot_of(r.config, r.robot) for r in runs]
    for shown, robot in zip(runs, robots, strict=True):
        if shown.trace.position.ndim != 2 or shown.trace.position.shape[1] != robot.n:
            raise ConfigError(
                f"{shown.label}: trace has joint arrays of shape {shown.trace.position.shape}; "
                f"robot '{robot.name}' has {robot.n} joints")
    vis = static_visualizer() if vis is None else vis
    datas = [replay_data(r.trace, fps, fault_actuators(
        r.config.get("faults", []), [a.name for a in robot.valve_actuators], robot.joint_names))
        for r, robot in zip(runs, robots, strict=True)]
    palette, colours, scale = _colours(datas, color_by, pressure_scale)
    anim = Animation(default_framerate=fps * speed)
    vis["hydftc"].delete()
    nodes = [robot.name if len(runs) == 1 else f"run{k + 1}" for k, robot in enumerate(robots)]
    drawn = [_draw_run(vis, anim, shown, nodes[k], palette, colours[k], datas[k], robot)
             for k, (shown, robot) in enumerate(zip(runs, robots, strict=True))]
    size = view_scale(drawn)
    shifts = [SIDE_SPACING * size * k if layout == "side" else 0.0 for k in range(len(runs))]
    for node, shift in zip(nodes, shifts, strict=True):
        offset = np.eye(4)
        offset[0, 3] = shift
        vis["hydftc"][node].set_transform(offset)
    reach = np.vstack([d.reach + [shift, 0.0, 0.0] for d, shift in zip(drawn, shifts, strict=True)])
    lift = np.eye(4)
    lift[2, 3] = GROUND_CLEARANCE - min(0.0, float(reach[:, 2].min()))
    vis["hydftc"].set_transform(lift)
    centre = 0.5 * (reach.min(axis=0) + reach.max(axis=0)) + lift[:3, 3]
    set_side_camera(vis, centre, size * (1.0 + 0.5 * (len(runs) - 1) * (layout == "side")))
    vis.set_animation(anim, play=play)
    if isinstance(vis.window, StaticWindow):
        vis.window.overlay = overlay_html(drawn, fps * speed, fps, color_by, palette, scale)
    return vis


def replay_trace(
    trace: Trace,
    config: Mapping[str, Any],
    vis: meshcat.Visualizer | None = None,
    *,
    robot: Robot | None = None,
    label: str = "run",
    **options: Any,
) -> meshcat.Visualizer:
    """Draw the robot of `config` and animate it along `trace` (one run of `replay_runs`).

    Args:
        trace: Recorded signals of the run.
        config: The resolved configuration the run used (``robot.urdf``).
        vis: Where to draw (a live or static Visualizer); None: a new static one.
        robot: The loaded robot, if already at hand (else loaded from ``config``).
        label: The run's name on screen.
        **options: fps, speed, color_by, play, pressure_scale (see `replay_runs`).
    """
    return replay_runs([Shown(label, trace, config, robot)], vis, **options)


def positions_trace(time: np.ndarray, q: np.ndarray) -> Trace:
    """A Trace of positions only (the rest NaN: grey barrels, no fault), for a q(t) replay.

    Args:
        time: Sample times (R,) [s], increasing.
        q: Joint positions (R, n) [rad].

    Raises:
        ConfigError: If the shapes disagree or a value is not finite.
    """
    time, q = np.asarray(time, dtype=float), np.asarray(q, dtype=float)
    if time.ndim != 1 or q.ndim != 2 or len(q) != len(time):
        raise ConfigError(f"replay of q(t): time has shape {time.shape} and q {q.shape}; "
                          "expected (R,) and (R, n)")
    if not (np.isfinite(time).all() and np.isfinite(q).all()):
        raise ConfigError("replay of q(t): time and q must be finite")
    trace = allocate_trace(q.shape[1], len(time), 0)
    trace.time[:] = time
    trace.position[:] = q
    trace.desired[:] = q
    return trace


def replay_positions(
    robot: Robot | str, time: np.ndarray, q: np.ndarray, html: str | Path | None = None,
    **options: Any,
) -> meshcat.Visualizer | Path:
    """Replay a plain q(t) array of `robot` (a Robot, a URDF path or a shipped robot's name).

    Args:
        robot: The robot the positions are of.
        time: Sample times (R,) [s].
        q: Joint positions (R, n) [rad].
        html: Write this standalone HTML file; None: return the static Visualizer (in
            Jupyter, ``.render_static()`` shows it inline).
        **options: See `replay_runs`.
    """
    robot = robot if isinstance(robot, Robot) else load_robot(robot)
    shown = Shown("q(t)", positions_trace(time, q), {}, robot)
    if html is not None:
        return export_runs_html([shown], html, **options)
    return replay_runs([shown], **options)


def _scale(data: ReplayData, pressure_scale: float | None) -> float:
    """Half-range of the pressure colour map [Pa] (see :func:`replay_trace`)."""
    if pressure_scale is None:
        largest = float(np.nanmax(np.abs(data.pressure_difference), initial=0.0))
        return largest if largest > 0.0 else 1.0
    if not (math.isfinite(pressure_scale) and pressure_scale > 0.0):
        raise ConfigError(f"replay pressure_scale = {pressure_scale!r} must be > 0 [Pa]")
    return float(pressure_scale)


def _animate_colours(
    anim: Animation, root: meshcat.Visualizer,
    drawings: Sequence[CylinderDrawing | RotaryDrawing], colour: np.ndarray, count: int,
) -> None:
    """Visibility tracks of the colour variants: one key at each change (discrete tracks)."""
    last = len(colour) - 1
    for drawing in drawings:
        c = colour[:, drawing.actuator]  # (F,)
        changes = np.concatenate([[0], np.flatnonzero(np.diff(c)) + 1, [last]])
        for k in range(count):
            for frame in np.unique(changes):
                with anim.at_frame(root, int(frame)) as f:
                    node = f["actuators"][drawing.name]["barrel"][f"color{k}"]
                    node.set_property("visible", "boolean", bool(c[frame] == k))


# --------------------------------------------------------------------------- outputs


def _hex_css(color: int) -> str:
    return f"#{color:06x}"


def overlay_html(drawn: Sequence[Drawn], clip_rate: float, fps: int, color_by: str,
                 palette: Sequence[int], scale: float) -> str:
    """The on-screen overlay of a static replay: time, fault states, colour legend.

    A script reads the player's clip time (``viewer.animator.time``) every animation frame and
    shows the simulated time and, per run and actuator, its fault state at that frame (from
    `ReplayData.fault_state`, sent as one digit per frame); it also opens meshcat's control
    panel and its Animations folder (play / pause, time scale) so the player is visible.

    Args:
        drawn: The runs drawn, in screen order.
        clip_rate: Animation frames per second of clip time (fps * speed) [1/s].
        fps: Frames per simulated second [1/s].
        color_by: What the barrel colours show ("pressure" or "fault").
        palette: The barrel colours, 0xRRGGBB.
        scale: Half-range of the pressure map [Pa] (pressure colours only).
    """
    runs = [{"label": d.label, "t0": float(d.data.time[0]), "actuators": list(d.actuators),
             "states": ["".join(map(str, d.data.fault_state[:, i])) for i in
                        range(len(d.actuators))]} for d in drawn]
    swatches = "".join(f'<span style="background:{_hex_css(c)}">&nbsp;&nbsp;&nbsp;</span>'
                       for c in palette)
    if color_by == "pressure":
        bar = scale * 1e-5  # [bar]
        legend = (f"barrel colour: P1 &minus; P2 from &minus;{bar:.0f} bar {swatches} "
                  f"+{bar:.0f} bar")
    else:
        legend = "barrel colour: " + ", ".join(
            f'<span style="background:{_hex_css(c)}">&nbsp;&nbsp;&nbsp;</span> {html_text(label)}'
            for c, label in zip(palette, FAULT_LABELS, strict=True))
    data = script_json({"runs": runs, "rate": clip_rate, "fps": fps, "labels": FAULT_LABELS})
    return f"""<div id="hydftc-overlay" style="position:absolute;left:10px;top:10px;
 background:rgba(255,255,255,0.88);color:#111;font:14px sans-serif;padding:8px 12px;
 border-radius:4px;pointer-events:none">
 <div id="hydftc-time" style="font-weight:bold">t = 0.00 s</div>
 <div id="hydftc-faults"></div>
 <div id="hydftc-legend" style="margin-top:4px">{legend}</div>
</div>
<script>
(function () {{
  const data = {data};
  const faults = document.getElementById("hydftc-faults");
  const time = document.getElementById("hydftc-time");
  const lines = data.runs.map(function (run) {{
    const line = document.createElement("div");
    faults.appendChild(line);
    return line;
  }});
  function show() {{
    const clip = viewer.animator ? viewer.animator.time : 0;
    const frame = Math.max(0, Math.round(clip * data.rate));
    time.textContent = "t = " + (frame / data.fps).toFixed(2) + " s";
    data.runs.forEach(function (run, r) {{
      const k = Math.min(frame, run.states[0].length - 1);
      lines[r].textContent = run.label + ": " + run.actuators.map(function (name, i) {{
        return name + " " + data.labels[Number(run.states[i][k])];
      }}).join(", ");
    }});
    requestAnimationFrame(show);
  }}
  if (viewer.gui) {{ viewer.gui.open(); }}
  if (viewer.animator && viewer.animator.folder) {{ viewer.animator.folder.open(); }}
  show();
}})();
</script>"""


def export_runs_html(runs: Sequence[Shown], path: str | Path, **options: Any) -> Path:
    """Write several runs' replay as ONE standalone HTML file that plays offline (atomic).

    Args:
        runs: The runs (see `replay_runs`).
        path: The HTML file to write.
        **options: Passed to `replay_runs` (layout, fps, speed, color_by, play, ...).

    Returns:
        The path written.
    """
    vis = replay_runs(runs, static_visualizer(f"hydftc replay: {Path(path).stem}"), **options)
    return write_atomic(path, vis.static_html())


def export_html(
    trace: Trace, config: Mapping[str, Any], path: str | Path, **options: Any
) -> Path:
    """Write one run's replay as ONE standalone HTML file that plays offline (atomic write).

    Args:
        trace: Recorded signals of the run.
        config: The resolved configuration the run used.
        path: The HTML file to write.
        **options: Passed to `replay_runs` (fps, speed, color_by, play), ``robot``, ``label``.

    Returns:
        The path written.
    """
    robot, label = options.pop("robot", None), options.pop("label", "run")
    return export_runs_html([Shown(label, trace, config, robot)], path, **options)


def notebook_replay(
    trace: Trace, config: Mapping[str, Any], height: int = NOTEBOOK_HEIGHT, **options: Any
) -> Any:
    """The replay as an inline Jupyter view (an ``IPython.display.HTML`` iframe, no server).

    Args:
        trace: Recorded signals of the run.
        config: The resolved configuration the run used.
        height: Height of the view [px].
        **options: Passed to :func:`replay_trace`.
    """
    return replay_trace(trace, config, **options).render_static(height=height)


def _unpack(source: Any, config: Mapping[str, Any] | None) -> Shown:
    """The run of a RunResult, or of a Trace + config."""
    if isinstance(source, str | os.PathLike):
        raise ConfigError(f"replay takes runs, not paths: load {str(source)!r} with "
                          "hydftc.load_run first (or run `hydftc replay RECORD`)")
    if isinstance(source, Trace):
        if config is None:
            raise ConfigError("replay of a bare Trace needs the run's config (config=...)")
        return Shown("run", source, config)
    trace = getattr(source, "trace", None)
    if not isinstance(trace, Trace):
        raise ConfigError(
            f"cannot replay a {type(source).__name__}; give a RunResult "
            "or a Trace with config=..."
        )
    return Shown(str(getattr(source, "controller", "run")), trace,
                 source.config if config is None else config)


def _labels(runs: list[Shown]) -> list[Shown]:
    """Runs whose labels repeat get a number (two records of one controller)."""
    names = [r.label for r in runs]
    return [r._replace(label=f"{r.label} [{k + 1}]") if names.count(r.label) > 1 else r
            for k, r in enumerate(runs)]


def serve(host: str = LOOPBACK) -> meshcat.Visualizer:
    """A live Visualizer on a new meshcat server listening on `host` only (stop: `close`)."""
    server = start_server(host)
    try:
        vis = meshcat.Visualizer(zmq_url=server.zmq_url)
    except BaseException:
        server.process.kill()
        raise
    vis.window.server_proc = server.process
    return vis


def replay(
    source: Any,
    config: Mapping[str, Any] | None = None,
    *,
    html: str | Path | None = None,
    fps: int = DEFAULT_FPS,
    speed: float = DEFAULT_SPEED,
    color_by: str = "pressure",
    open_browser: bool = False,
    layout: str = "side",
    host: str = LOOPBACK,
) -> meshcat.Visualizer | Path:
    """Replay one or several runs live in meshcat, or export them as standalone HTML.

    Args:
        source: A RunResult (with ``.trace`` and ``.config``; a record file is loaded with
            ``hydftc.load_run``), a Trace (then `config` is required), or a list of those.
        config: The run's resolved configuration (overrides the source's).
        html: Write this standalone HTML file instead of starting a server.
        fps: Animation frames per simulated second [1/s].
        speed: Playback speed, simulated seconds per real second [-].
        color_by: "pressure" or "fault".
        open_browser: Open the live viewer in the default web browser.
        layout: Several runs "side" by side or "overlay"-ed.
        host: Address the live server listens on (default: this machine only).

    Returns:
        The HTML path when `html` is given, else the live Visualizer (its URL is printed; stop
        its server with :func:`close`).
    """
    sources = source if isinstance(source, list) else [source]
    runs = _labels([_unpack(s, config) for s in sources])
    options: dict[str, Any] = {"fps": fps, "speed": speed, "color_by": color_by,
                               "layout": layout}
    if html is not None:
        return export_runs_html(runs, html, **options)
    _check_settings(fps, speed, color_by)
    runs = [r._replace(robot=_robot_of(r.config, r.robot)) for r in runs]
    vis = serve(host)  # prints its URL
    try:
        replay_runs(runs, vis, **options)
    except BaseException:
        close(vis)
        raise
    if open_browser:
        vis.open()
    return vis
