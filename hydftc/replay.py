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

Command line (registered by :func:`add_replay_command`)::

    hydftc replay RECORD [--html OUT.html] [--speed X] [--fps N] [--color-by pressure|fault]
"""

from __future__ import annotations

import argparse
import base64
import math
import os
import sys
import time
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

from hydftc.atomic import write_atomic
from hydftc.errors import ConfigError
from hydftc.model.robot import Robot, load_robot
from hydftc.model.tree import joint_kind_and_axis
from hydftc.simulation.trace import Trace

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
SWITCH_ON = 0.5
"""A switching-term sample at or above this value counts as set [-] (as in hydftc.metrics)."""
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
ACTUAL_PATH_COLOR = 0xff7f0e
REFERENCE_PATH_COLOR = 0x2ca02c
TARGET_RADIUS = 0.015
"""Radius of the reference-position marker [m]."""
TARGET_OPACITY = 0.5
CAMERA_DISTANCE = 1.1
"""Camera distance from the robot's centre [m] for the default side view."""
CAMERA_DIRECTION = (0.25, -1.0, 0.25)
"""Direction from the robot's centre to the camera (world frame; -y looks at the x-z plane)."""
NOTEBOOK_HEIGHT = 400
"""Height of the inline notebook view [px]."""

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
            title=self.title, mainminjs=viewer_js.read_text(encoding="utf-8"), commands=commands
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
        fault_state: 0 healthy, 1 leaking (true leakage > 0), 2 switch set without leakage (F, n).
    """

    time: np.ndarray
    position: np.ndarray
    desired: np.ndarray
    pressure_difference: np.ndarray
    fault_state: np.ndarray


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


def fault_state(trace: Trace, rows: np.ndarray) -> np.ndarray:
    """Fault state per frame and actuator (F, n): 0 healthy, 1 leaking, 2 switch only."""
    leaking = np.nan_to_num(trace.leakage_true[rows]) > 0.0
    switch = np.nan_to_num(trace.switch[rows]) >= SWITCH_ON
    return np.where(leaking, 1, np.where(switch, 2, 0))


def replay_data(trace: Trace, fps: int = DEFAULT_FPS) -> ReplayData:
    """Subsample a trace to animation frames (see :func:`frame_rows`)."""
    rows = frame_rows(trace.time, fps)
    return ReplayData(
        time=trace.time[rows] - trace.time[rows[0]],
        position=trace.position[rows],
        desired=trace.desired[rows],
        pressure_difference=trace.pressure_cap[rows] - trace.pressure_rod[rows],
        fault_state=fault_state(trace, rows),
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
        index: Actuator (= joint) index.
        base_frame: Pinocchio frame id of the base pin.
        rod_frame: Pinocchio frame id of the rod pin.
        barrel_length: Barrel length from the base pin [m].
        barrel_radius: Barrel outer radius [m].
        rod_length: Rod length from the rod pin [m].
        rod_radius: Rod radius [m].
    """

    name: str
    index: int
    base_frame: int
    rod_frame: int
    barrel_length: float
    barrel_radius: float
    rod_length: float
    rod_radius: float


def cylinder_drawings(robot: Robot) -> list[CylinderDrawing]:
    """Barrel and rod dimensions of every cylinder actuator (see `rotary_drawings`)."""
    out = []
    for spec in robot.actuators:
        if spec.kind != "cylinder":
            continue
        barrel = BARREL_FRACTION * spec.retracted_length
        extended = spec.retracted_length + spec.stroke
        rod = min(extended - barrel + ROD_OVERLAP, spec.retracted_length)
        out.append(CylinderDrawing(
            spec.name, spec.joint_index, robot.model.getFrameId(spec.base_frame),
            robot.model.getFrameId(spec.rod_frame), barrel,
            BARREL_RADIUS_FACTOR * spec.bore / 2.0, rod, spec.rod / 2.0,
        ))
    return out


class RotaryDrawing(NamedTuple):
    """How one rotary actuator is drawn: a housing disc on its joint's axis.

    Attributes:
        name: Actuator name.
        index: Actuator (= joint) index.
        joint_id: Pinocchio joint id.
        placement: Pose of the disc in the joint frame (4, 4), its y axis on the joint axis.
    """

    name: str
    index: int
    joint_id: int
    placement: np.ndarray


def rotary_drawings(robot: Robot) -> list[RotaryDrawing]:
    """The housing disc of every rotary actuator (revolute joints only)."""
    out = []
    for spec in robot.actuators:
        if spec.kind != "rotary":
            continue
        joint_id = robot.model.getJointId(robot.joint_names[spec.joint_index])
        axis = joint_kind_and_axis(robot.model, joint_id)[1]  # revolute (checked at load)
        placement = np.eye(4)
        placement[:3, :3] = _align_y(axis)
        out.append(RotaryDrawing(spec.name, spec.joint_index, joint_id, placement))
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


def set_side_camera(vis: meshcat.Visualizer, target: Sequence[float]) -> None:
    """Point meshcat's default camera at `target` (3,) [m] from `CAMERA_DIRECTION`."""
    direction = np.asarray(CAMERA_DIRECTION, dtype=float)
    offset = CAMERA_DISTANCE * direction / np.linalg.norm(direction)  # world frame (3,)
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


def replay_trace(
    trace: Trace,
    config: Mapping[str, Any],
    vis: meshcat.Visualizer | None = None,
    *,
    fps: int = DEFAULT_FPS,
    speed: float = DEFAULT_SPEED,
    color_by: str = "pressure",
    robot: Robot | None = None,
    play: bool = True,
    pressure_scale: float | None = None,
) -> meshcat.Visualizer:
    """Draw the robot of `config` and animate it along `trace`.

    Args:
        trace: Recorded signals of the run.
        config: The resolved configuration the run used (``robot.urdf``).
        vis: Where to draw (a live or static Visualizer); None: a new static one.
        fps: Animation frames per simulated second [1/s].
        speed: Playback speed, simulated seconds per real second [-].
        color_by: "pressure" (P1 - P2 on a diverging map) or "fault" (fault state).
        robot: The loaded robot, if already at hand (else loaded from ``config``).
        play: Start playing when the page loads.
        pressure_scale: |P1 - P2| at either end of the colour map [Pa]; None: the largest
            |P1 - P2| of the shown frames over all actuators (so the cylinders compare).

    Returns:
        The Visualizer drawn into.

    Raises:
        ConfigError: An invalid setting, or a trace whose joint count is not the robot's.
    """
    _check_settings(fps, speed, color_by)
    robot = _robot_of(config, robot)
    if trace.position.ndim != 2 or trace.position.shape[1] != robot.n:
        raise ConfigError(
            f"trace has joint arrays of shape {trace.position.shape}; robot '{robot.name}' "
            f"has {robot.n} joints"
        )
    vis = static_visualizer() if vis is None else vis
    data = replay_data(trace, fps)
    model = robot.model
    pdata = model.createData()
    root = vis["hydftc"][robot.name]
    root.delete()

    geometry = pin.buildGeomFromUrdf(model, str(robot.path), pin.GeometryType.VISUAL)
    for obj in geometry.geometryObjects:
        shape, offset = _visual_geometry(obj)
        joint = obj.parentJoint
        parent = root["base"] if joint == 0 else root["joints"][model.names[joint]]
        node = parent[obj.name]
        node.set_object(shape, _material(obj.meshColor, BASE_OPACITY if joint == 0 else 1.0))
        node.set_transform(obj.placement.homogeneous @ offset)

    cylinders = cylinder_drawings(robot)
    if color_by == "pressure":
        palette = pressure_colors()
        colour = pressure_bins(data.pressure_difference, _scale(data, pressure_scale))  # (F, n)
    else:
        palette = list(FAULT_COLORS)
        colour = data.fault_state  # (F, n)
    rotaries = rotary_drawings(robot)
    bodies = [(cyl, mg.Cylinder(cyl.barrel_length, cyl.barrel_radius)) for cyl in cylinders]
    bodies += [(rot, mg.Cylinder(ROTARY_WIDTH, ROTARY_RADIUS)) for rot in rotaries]
    for drawing, shape in bodies:  # one variant per colour, the current one visible
        barrel = root["actuators"][drawing.name]["barrel"]
        for k, hexcolor in enumerate(palette):
            variant = barrel[f"color{k}"]
            variant.set_object(shape, mg.MeshPhongMaterial(color=hexcolor))
            variant.set_property("visible", bool(colour[0, drawing.index] == k))
    for cyl in cylinders:
        root["actuators"][cyl.name]["rod"].set_object(
            mg.Cylinder(cyl.rod_length, cyl.rod_radius), mg.MeshPhongMaterial(color=ROD_COLOR))

    frame = model.getFrameId(robot.end_effector)
    foot = np.empty((len(data.time), 3))  # (F, 3) [m]
    target = np.empty((len(data.time), 3))  # (F, 3) [m]
    anim = Animation(default_framerate=fps * speed)
    for k in range(len(data.time)):
        pin.framesForwardKinematics(model, pdata, data.desired[k])
        target[k] = pdata.oMf[frame].translation
        pin.framesForwardKinematics(model, pdata, data.position[k])
        foot[k] = pdata.oMf[frame].translation
        with anim.at_frame(root, k) as f:
            for jid in range(1, model.njoints):
                f["joints"][model.names[jid]].set_transform(pdata.oMi[jid].homogeneous)
            for cyl in cylinders:
                base = pdata.oMf[cyl.base_frame].translation
                rod = pdata.oMf[cyl.rod_frame].translation
                e = (rod - base) / np.linalg.norm(rod - base)  # (3,)
                node = f["actuators"][cyl.name]
                node["barrel"].set_transform(segment_transform(base, e, cyl.barrel_length))
                node["rod"].set_transform(segment_transform(rod, -e, cyl.rod_length))
            for rot in rotaries:
                f["actuators"][rot.name]["barrel"].set_transform(
                    pdata.oMi[rot.joint_id].homogeneous @ rot.placement)
            pose = np.eye(4)
            pose[:3, 3] = target[k]
            f["reference_marker"].set_transform(pose)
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
    reach = np.vstack([foot, target, np.zeros((1, 3))])  # the path and the base origin
    set_side_camera(vis, 0.5 * (reach.min(axis=0) + reach.max(axis=0)))
    vis.set_animation(anim, play=play)
    return vis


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
        c = colour[:, drawing.index]  # (F,)
        changes = np.concatenate([[0], np.flatnonzero(np.diff(c)) + 1, [last]])
        for k in range(count):
            for frame in np.unique(changes):
                with anim.at_frame(root, int(frame)) as f:
                    node = f["actuators"][drawing.name]["barrel"][f"color{k}"]
                    node.set_property("visible", "boolean", bool(c[frame] == k))


# --------------------------------------------------------------------------- outputs


def export_html(
    trace: Trace, config: Mapping[str, Any], path: str | Path, **options: Any
) -> Path:
    """Write the replay as ONE standalone HTML file that plays offline (atomic write).

    Args:
        trace: Recorded signals of the run.
        config: The resolved configuration the run used.
        path: The HTML file to write.
        **options: Passed to :func:`replay_trace` (fps, speed, color_by, robot, play).

    Returns:
        The path written.
    """
    vis = replay_trace(trace, config, static_visualizer(f"hydftc replay: {Path(path).stem}"),
                       **options)
    return write_atomic(path, vis.static_html())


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


def _unpack(source: Any, config: Mapping[str, Any] | None) -> tuple[Trace, Mapping[str, Any]]:
    """(trace, config) of a record path, a RunResult / loaded record, or a Trace + config."""
    if isinstance(source, str | os.PathLike):
        from hydftc.result import load_run

        source = load_run(source)
    if isinstance(source, Trace):
        if config is None:
            raise ConfigError("replay of a bare Trace needs the run's config (config=...)")
        return source, config
    trace = getattr(source, "trace", None)
    if not isinstance(trace, Trace):
        raise ConfigError(
            f"cannot replay a {type(source).__name__}; give a record path, a RunResult "
            "(or loaded record) or a Trace with config=..."
        )
    return trace, source.config if config is None else config


def replay(
    source: Any,
    config: Mapping[str, Any] | None = None,
    *,
    html: str | Path | None = None,
    fps: int = DEFAULT_FPS,
    speed: float = DEFAULT_SPEED,
    color_by: str = "pressure",
    open_browser: bool = False,
) -> meshcat.Visualizer | Path:
    """Replay a run live in meshcat, or export it as standalone HTML.

    Args:
        source: A record file path (``hydftc.load_run``), a RunResult or loaded record (with
            ``.trace`` and ``.config``), or a Trace (then `config` is required).
        config: The run's resolved configuration (overrides the source's).
        html: Write this standalone HTML file instead of starting a server.
        fps: Animation frames per simulated second [1/s].
        speed: Playback speed, simulated seconds per real second [-].
        color_by: "pressure" or "fault".
        open_browser: Open the live viewer in the default web browser.

    Returns:
        The HTML path when `html` is given, else the live Visualizer (its URL is printed; stop
        its server with :func:`close`).
    """
    trace, config = _unpack(source, config)
    options = {"fps": fps, "speed": speed, "color_by": color_by}
    if html is not None:
        return export_html(trace, config, html, **options)
    _check_settings(fps, speed, color_by)
    robot = _robot_of(config, None)
    vis = meshcat.Visualizer()  # starts the local server and prints its URL
    try:
        replay_trace(trace, config, vis, robot=robot, **options)
    except BaseException:
        close(vis)
        raise
    if open_browser:
        vis.open()
    return vis


# --------------------------------------------------------------------------- command line
def _fps(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= MAX_FPS:
        raise argparse.ArgumentTypeError(f"{text!r} must be an integer in [1, {MAX_FPS}]")
    return value


def _speed(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a number > 0")
    return value


def _cmd_replay(args: argparse.Namespace) -> int:
    options = {"fps": args.fps, "speed": args.speed, "color_by": args.color_by}
    if args.html:
        start = time.perf_counter()
        path = replay(args.record, html=args.html, **options)
        size = Path(path).stat().st_size / 1e6
        print(f"wrote {path} ({size:.1f} MB, {time.perf_counter() - start:.1f} s)")
        return 0
    vis = replay(args.record, open_browser=args.open, **options)
    try:
        print("serving the replay; press Ctrl+C to stop", file=sys.stderr)
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        return 0
    finally:
        close(vis)


def add_replay_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``replay RECORD [--html OUT.html] [--speed X] [--fps N] [--color-by M]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``replay`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser(
        "replay", help="replay a run record in meshcat",
        description="Animate a run record in meshcat: live in the browser (a local server), "
        "or as one standalone HTML file with --html.")
    parser.add_argument("record", metavar="RECORD", help="run record file (HDF5)")
    parser.add_argument("--html", metavar="OUT.html",
                        help="write a standalone HTML file instead of serving")
    parser.add_argument("--speed", type=_speed, default=DEFAULT_SPEED, metavar="X",
                        help=f"playback speed, simulated s per real s (default: {DEFAULT_SPEED})")
    parser.add_argument("--fps", type=_fps, default=DEFAULT_FPS, metavar="N",
                        help=f"frames per simulated second (default: {DEFAULT_FPS})")
    parser.add_argument("--color-by", choices=COLOR_MODES, default="pressure",
                        help="barrel colour: chamber pressure difference or fault state "
                        "(default: pressure)")
    parser.add_argument("--open", action="store_true", help="open the live viewer in a browser")
    parser.set_defaults(handler=_cmd_replay)
    return parser
