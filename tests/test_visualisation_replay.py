"""hydftc.visualisation.replay: frame sampling, colours, scene geometry, HTML export, CLI."""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from signal import SIGTERM

import numpy as np
import pinocchio as pin
import pytest
import umsgpack
from sockets import listening

import hydftc
from hydftc import ConfigError, build_scenario, load_config, load_robot, simulate
from hydftc.cli.replay import add_replay_command
from hydftc.simulation.trace import allocate_trace
from hydftc.visualisation.replay import (
    CAMERA_DISTANCE,
    COLOR_MODES,
    GROUND_CLEARANCE,
    PRESSURE_BINS,
    SIDE_SPACING,
    Shown,
    StaticWindow,
    close,
    cylinder_drawings,
    export_html,
    fault_state,
    frame_rows,
    html_text,
    linkage_drawings,
    notebook_replay,
    pressure_bins,
    replay,
    replay_positions,
    replay_runs,
    replay_trace,
    rotary_drawings,
    script_json,
    segment_transform,
    static_visualizer,
)
from hydftc.visualisation.replay_meshes import SKINS, mesh_directory

REPO = Path(__file__).resolve().parent.parent
PAPER_FIG = REPO / "configs" / "paper_fig.toml"
DURATION = 1.0  # [s]
SHORT = {
    "simulation.duration": DURATION,
    "metrics.healthy_window": [0.2, 0.5],
    "metrics.faulty_window": [0.5, 1.0],
    "faults": [{"actuator": "hip_cylinder", "profile": "step", "onset": 0.5, "final": 1.0e-9}],
    "controller.detection_ignore_until": 0.1,
}


@pytest.fixture(scope="module")
def run():
    """A 1 s run of the paper's scenario with a step leakage fault on the hip at 0.5 s."""
    config = load_config(PAPER_FIG, SHORT)
    return simulate(build_scenario(config), "proposed")


def commands(html: str) -> list[dict]:
    """The meshcat commands inlined in a static page, decoded."""
    blobs = re.findall(r'base64,([A-Za-z0-9+/=]+)"', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def clips(html: str) -> dict[str, dict]:
    """Animation clips by path."""
    (anim,) = [c for c in commands(html) if c["type"] == "set_animation"]
    return {a["path"]: a["clip"] for a in anim["animations"]}


def track(clip: dict, name: str) -> list[dict]:
    (t,) = [t for t in clip["tracks"] if t["name"] == name]
    return t["keys"]


def rotation(quaternion) -> np.ndarray:
    """Rotation matrix of a three.js quaternion [x, y, z, w]."""
    x, y, z, w = quaternion
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


# --------------------------------------------------------------------------- sampling, colours
def test_frame_rows_pick_the_nearest_record_to_each_frame_time():
    time = np.arange(2001) * 1e-3  # (R,) [s]
    rows = frame_rows(time, 30)
    assert len(rows) == 61
    np.testing.assert_allclose(time[rows], np.arange(61) / 30, atol=0.5e-3 + 1e-12)


def test_frame_rows_ignore_unwritten_rows_and_reject_an_empty_trace():
    time = np.full(100, np.nan)
    time[:50] = np.arange(50) * 0.01
    rows = frame_rows(time, 10)
    assert rows.max() < 50 and len(rows) == 5
    with pytest.raises(ConfigError, match="no recorded row"):
        frame_rows(np.full(3, np.nan), 30)


def test_pressure_bins_map_the_range_onto_the_colours_with_zero_neutral():
    scale = 2.0e6  # [Pa]
    dp = np.array([[-scale, 0.0], [scale, np.nan], [-10 * scale, 0.1 * scale]])
    bins = pressure_bins(dp, scale)
    middle = PRESSURE_BINS // 2
    np.testing.assert_array_equal(bins, [[0, middle], [PRESSURE_BINS - 1, middle], [0, middle]])


def test_fault_state_is_leaking_first_then_switch():
    trace = allocate_trace(2, 3, 3)
    trace.leakage_true[:] = [[0.0, 0.0], [1e-9, 0.0], [1e-9, np.nan]]
    trace.switch[:] = [[0.0, 1.0], [1.0, 0.0], [0.0, np.nan]]
    np.testing.assert_array_equal(fault_state(trace, np.arange(3)), [[0, 2], [1, 0], [1, 0]])


def test_segment_transform_lays_the_y_axis_along_the_segment():
    rng = np.random.default_rng(4)
    directions = [np.array([0.0, 1.0, 0.0]), np.array([0.0, -1.0, 0.0])]
    directions += [d / np.linalg.norm(d) for d in rng.normal(size=(20, 3))]
    start = np.array([0.1, -0.2, 0.3])
    for e in directions:
        pose = segment_transform(start, e, 0.4)
        r = pose[:3, :3]
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(r[:, 1], e, atol=1e-12)
        np.testing.assert_allclose(pose[:3, 3], start + 0.2 * e, atol=1e-12)


# --------------------------------------------------------------------------- scene
def test_animation_frames_speed_and_cylinders_follow_the_pivots(run, leg):
    fps, speed = 20, 2.0
    html = replay_trace(run.trace, run.config, fps=fps, speed=speed, robot=leg).static_html()
    by_path = clips(html)
    rows = frame_rows(run.trace.time, fps)
    assert len(rows) == round(DURATION * fps)  # 1 s at 20 fps: frames 0 ... 19 (t < 1 s)
    for cyl in cylinder_drawings(leg):
        spec = leg.valve_actuators[cyl.actuator]
        barrel = by_path[f"/meshcat/hydftc/hyq_leg/actuators/{cyl.name}/barrel"]
        rod = by_path[f"/meshcat/hydftc/hyq_leg/actuators/{cyl.name}/rod"]
        assert barrel["fps"] == pytest.approx(fps * speed)
        keys = track(barrel, ".position"), track(barrel, ".quaternion")
        rod_keys = track(rod, ".position"), track(rod, ".quaternion")
        assert [k["time"] for k in keys[0]] == list(range(len(rows)))
        for k in (0, len(rows) // 2, len(rows) - 1):
            q = run.trace.position[rows[k]]
            base = leg.frame_position(spec.base_frame, q)
            tip = leg.frame_position(spec.rod_frame, q)
            e = (tip - base) / np.linalg.norm(tip - base)
            np.testing.assert_allclose(keys[0][k]["value"], base + 0.5 * cyl.barrel_length * e,
                                       atol=1e-9)
            np.testing.assert_allclose(rotation(keys[1][k]["value"])[:, 1], e, atol=1e-9)
            np.testing.assert_allclose(rod_keys[0][k]["value"], tip - 0.5 * cyl.rod_length * e,
                                       atol=1e-9)
        # the rod stays inside the pin-to-pin segment and overlaps the barrel over the stroke
        assert cyl.rod_length <= spec.retracted_length
        assert cyl.rod_length + cyl.barrel_length > spec.retracted_length + spec.stroke


@pytest.mark.parametrize("color_by", COLOR_MODES)
def test_exactly_one_colour_variant_is_visible_at_every_frame(run, leg, color_by):
    html = replay_trace(run.trace, run.config, color_by=color_by, robot=leg).static_html()
    by_path = clips(html)
    rows = frame_rows(run.trace.time, 30)
    for cyl in cylinder_drawings(leg):
        prefix = f"/meshcat/hydftc/hyq_leg/actuators/{cyl.name}/barrel/color"
        variants = sorted(p for p in by_path if p.startswith(prefix))
        visible = np.zeros((len(variants), len(rows)), dtype=bool)
        for v, path in enumerate(variants):
            keys = track(by_path[path], ".visible")
            times = np.array([k["time"] for k in keys])
            values = np.array([k["value"] for k in keys])
            # discrete track: each frame shows the value of the last key at or before it
            visible[v] = values[np.searchsorted(times, np.arange(len(rows)), side="right") - 1]
        np.testing.assert_array_equal(visible.sum(axis=0), 1)
        if color_by == "fault":
            state = fault_state(run.trace, rows)[:, cyl.actuator]
            np.testing.assert_array_equal(np.argmax(visible, axis=0), state)
            if cyl.name == "hip_cylinder":  # the step fault at 0.5 s turns the barrel red
                assert state[0] != 1 and state[-1] == 1


def test_foot_paths_are_the_forward_kinematics_of_q_and_q_d(run, leg):
    html = replay_trace(run.trace, run.config, robot=leg).static_html()
    lines = {c["path"]: c for c in commands(html) if c["type"] == "set_object"
             and c["object"]["object"]["type"] == "Line"}
    rows = frame_rows(run.trace.time, 30)
    for name, signal in (("actual", run.trace.position), ("reference", run.trace.desired)):
        obj = lines[f"/meshcat/hydftc/hyq_leg/paths/{name}"]["object"]
        data = obj["geometries"][0]["data"]["attributes"]["position"]
        points = np.frombuffer(data["array"].data, dtype=np.float32).reshape(-1, 3)
        expected = np.array([leg.frame_position("foot", signal[r]) for r in rows])
        np.testing.assert_allclose(points, expected, atol=1e-6)


def test_settings_are_checked(run):
    with pytest.raises(ConfigError, match=r"fps = 0 must be an integer in \[1, 240\]"):
        replay_trace(run.trace, run.config, fps=0)
    with pytest.raises(ConfigError, match="speed = -1.0 must be a finite number > 0"):
        replay_trace(run.trace, run.config, speed=-1.0)
    with pytest.raises(ConfigError, match="color_by = 'pink' is not one of 'pressure', 'fault'"):
        replay_trace(run.trace, run.config, color_by="pink")
    with pytest.raises(ConfigError, match="pressure_scale = 0.0 must be > 0"):
        replay_trace(run.trace, run.config, pressure_scale=0.0)
    narrow = run.trace._replace(position=run.trace.position[:, :1])
    with pytest.raises(ConfigError, match="has 2 joints"):
        replay_trace(narrow, run.config)
    with pytest.raises(ConfigError, match="needs the run's config"):
        replay(run.trace, html="unused.html")
    with pytest.raises(ConfigError, match="cannot replay a int"):
        replay(3)


# --------------------------------------------------------------------------- outputs
def test_export_writes_one_standalone_file_atomically(run, tmp_path):
    out = tmp_path / "sub" / "replay.html"
    assert replay(run, html=out, fps=10) == out
    html = out.read_text(encoding="utf-8")
    assert "new MeshCat.Viewer" in html
    assert not re.search(r"<(script|link)[^>]*\b(src|href)=", html)  # nothing to fetch
    assert any(c["type"] == "set_animation" for c in commands(html))
    assert sorted(p.name for p in out.parent.iterdir()) == ["replay.html"]
    assert out.stat().st_mode & 0o777 == 0o644


def test_notebook_view_inlines_the_static_page(run):
    view = notebook_replay(run.trace, run.config, height=300, fps=5)
    assert 'height: 300px' in view.data and "srcdoc=" in view.data
    assert "MeshCat.Viewer" in view.data


class _Tee:
    """Sends every command to two meshcat windows."""

    def __init__(self, *windows):
        self.windows = windows

    def send(self, command):
        for window in self.windows:
            window.send(command)


def test_static_window_records_what_the_meshcat_server_serves(run, leg):
    """The same commands through meshcat's real server and through StaticWindow."""
    import meshcat

    live = meshcat.Visualizer()  # starts meshcat's ZeroMQ server subprocess
    proc = live.window.server_proc
    try:
        static = StaticWindow()
        tee = meshcat.Visualizer(window=_Tee(live.window, static))
        replay_trace(run.trace, run.config, tee, fps=5, robot=leg)
        served = commands(live.static_html())
        assert served == commands(static.get_scene())
        assert any(c["type"] == "set_animation" for c in served)
    finally:
        close(live)
    assert proc.poll() is not None  # the server is gone


def test_live_replay_starts_a_server_and_close_stops_it(run, capsys):
    vis = replay(run, fps=5)
    try:
        assert vis.url().startswith("http://127.0.0.1:")
        assert vis.url() in capsys.readouterr().out
    finally:
        close(vis)
    assert vis.window.server_proc.poll() is not None
    close(vis)  # idempotent
    close(static_visualizer())  # nothing to stop


# --------------------------------------------------------------------------- command line
def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hydftc")
    add_replay_command(parser.add_subparsers(dest="command", required=True))
    return parser


def test_replay_command_arguments():
    args = _parser().parse_args(["replay", "run.h5", "--html", "o.html", "--speed", "0.5",
                                 "--fps", "24", "--color-by", "fault"])
    assert (args.records, args.html, args.speed, args.fps, args.color_by) == (
        ["run.h5"], "o.html", 0.5, 24, "fault")
    defaults = _parser().parse_args(["replay", "run.h5", "b.h5"])
    assert (defaults.records, defaults.html, defaults.speed, defaults.fps, defaults.color_by,
            defaults.layout, defaults.host) == (["run.h5", "b.h5"], None, 1.0, 30, "pressure",
                                                "side", "127.0.0.1")
    assert callable(defaults.handler)


@pytest.mark.parametrize(("option", "value"), [("--fps", "0"), ("--fps", "x"),
                                               ("--speed", "-2"), ("--speed", "nan")])
def test_replay_command_rejects_bad_values(option, value, capsys):
    with pytest.raises(SystemExit):
        _parser().parse_args(["replay", "run.h5", option, value])
    assert f"{value!r} must be" in capsys.readouterr().err


def test_export_html_of_an_empty_trace_is_refused(run, tmp_path):
    empty = allocate_trace(2, 4, 4)
    with pytest.raises(ConfigError, match="no recorded row"):
        export_html(empty, run.config, tmp_path / "x.html")
    assert not list(tmp_path.iterdir())


def test_replay_command_exports_a_record(run, tmp_path, capsys):
    record = run.save(tmp_path / "run.h5")
    out = tmp_path / "run.html"
    args = _parser().parse_args(["replay", str(record), "--html", str(out), "--fps", "10",
                                 "--color-by", "fault"])
    assert args.handler(args) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    marker = clips(out.read_text(encoding="utf-8"))["/meshcat/hydftc/hyq_leg/reference_marker"]
    assert len(track(marker, ".position")) == round(DURATION * 10)


def test_replay_of_a_path_says_to_load_it_first(tmp_path):
    with pytest.raises(ConfigError, match="load .* with hydftc.load_run first"):
        replay(tmp_path / "missing.h5", html=tmp_path / "x.html")


J3_AXIS = '<joint name="j3" type="revolute">'


@pytest.mark.parametrize("axis", ["0 1 0", "0 0 1", "0.6 0 0.8"])  # RY, RZ, RevoluteUnaligned
def test_rotary_actuator_is_drawn_on_its_joint_axis(tmp_path, test_robots_dir, axis):
    text = (test_robots_dir / "planar3_rotary.urdf").read_text()
    head, tail = text.split(J3_AXIS)
    path = tmp_path / "planar3_rotary.urdf"
    tail = tail.replace('<axis xyz="0 1 0"/>', f'<axis xyz="{axis}"/>', 1)
    path.write_text(head + J3_AXIS + tail)
    robot = load_robot(path)
    unit = np.array(axis.split(), dtype=float)
    rows = 101
    trace = allocate_trace(robot.n, rows, rows)
    trace.time[:] = np.linspace(0.0, 1.0, rows)
    trace.position[:] = np.linspace(-0.3, 0.4, rows)[:, None] * np.array([1.0, -0.5, 2.0])
    trace.desired[:] = trace.position
    trace.pressure_cap[:] = 1e7 * np.linspace(0.2, 0.9, rows)[:, None]
    trace.pressure_rod[:] = 5e6
    (drawing,) = rotary_drawings(robot)
    assert drawing.name == "rotary3" and drawing.actuator == 2
    html = replay_trace(trace, {}, robot=robot, fps=10).static_html()
    by_path = clips(html)
    housing = by_path[f"/meshcat/hydftc/{robot.name}/actuators/rotary3/barrel"]
    positions, rotations = track(housing, ".position"), track(housing, ".quaternion")
    data = robot.model.createData()
    for key, turn in zip(positions, rotations, strict=True):
        q = trace.position[frame_rows(trace.time, 10)[key["time"]]]
        pin.forwardKinematics(robot.model, data, q)
        joint = data.oMi[drawing.joint_id]
        np.testing.assert_allclose(key["value"], joint.translation, atol=1e-9)
        np.testing.assert_allclose(rotation(turn["value"])[:, 1], joint.rotation @ unit, atol=1e-9)
    variants = [p for p in by_path if p.startswith(
        f"/meshcat/hydftc/{robot.name}/actuators/rotary3/barrel/color")]
    assert len(variants) == PRESSURE_BINS  # coloured like the cylinders


def _segment_ends(clip: dict, frame: int, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (3,) [m] of a drawn segment (a meshcat cylinder along y, centred)."""
    centre = np.array(track(clip, ".position")[frame]["value"])
    axis = rotation(track(clip, ".quaternion")[frame]["value"])[:, 1]
    return centre - 0.5 * length * axis, centre + 0.5 * length * axis


def test_four_bar_is_drawn_closed_at_its_pins(planar3_machine):
    """Rocker A -> D and coupler C -> D meet at the closed form's pin D, the cylinder E -> D."""
    from hydftc.model.linkage import four_bar_length

    robot = planar3_machine
    rows = 3
    trace = allocate_trace(robot.n, rows, rows)
    trace.time[:] = [0.0, 0.1, 0.2]
    trace.position[:] = [[0.0, 0.5, -0.9], [0.3, 1.1, 0.0], [-0.5, 1.7, 0.95]]  # j3 in [-1, 1]
    trace.desired[:] = trace.position
    trace.pressure_cap[:], trace.pressure_rod[:] = 8e6, 4e6
    (link,) = linkage_drawings(robot)
    bar, spec = robot.four_bars[2], robot.valve_actuators[2]
    assert (link.name, link.actuator) == ("cylinder3", 2) and spec.linkage is not None
    assert not any(cyl.name == "cylinder3" for cyl in cylinder_drawings(robot))
    by_path = clips(replay_trace(trace, {}, robot=robot, fps=10).static_html())
    node = f"/meshcat/hydftc/{robot.name}/actuators/cylinder3"
    for frame, q in enumerate(trace.position):
        ground, base, output = (robot.frame_position(name, q) for name in
                                (spec.linkage.ground, spec.linkage.base, spec.linkage.output))
        a, d_rocker = _segment_ends(by_path[f"{node}/rocker"], frame, bar.rocker)
        c, d_coupler = _segment_ends(by_path[f"{node}/coupler"], frame, bar.coupler)
        e, _ = _segment_ends(by_path[f"{node}/barrel"], frame, link.cylinder.barrel_length)
        d_rod, _ = _segment_ends(by_path[f"{node}/rod"], frame, link.cylinder.rod_length)
        for what, drawn, pin_position in (("A", a, ground), ("C", c, output), ("E", e, base),
                                          ("D coupler", d_coupler, d_rocker),
                                          ("D rod", d_rod, d_rocker)):
            np.testing.assert_allclose(drawn, pin_position, atol=1e-9, err_msg=f"{what} {q}")
        # D closes the loop: |E D| is the closed-form cylinder length, D lies in the plane of A,
        # E and C (the linkage plane across the joint axis)
        length = four_bar_length(q[2], bar.vector())[0]  # [m]
        assert np.linalg.norm(d_rocker - base) == pytest.approx(length, abs=1e-9)
        normal = np.cross(output - ground, base - ground)
        assert abs((d_rocker - ground) @ normal) < 1e-9 * np.linalg.norm(normal)


# ------------------------------------------------------------------- meshes, layout, overlay
def objects(html: str) -> dict[str, dict]:
    """set_object commands by path."""
    return {c["path"]: c["object"] for c in commands(html) if c["type"] == "set_object"}


def transforms(html: str) -> dict[str, np.ndarray]:
    """Static set_transform matrices (4, 4) by path."""
    return {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands(html)
            if c["type"] == "set_transform"}


def test_hyq_leg_is_drawn_with_the_example_robot_data_meshes(run, leg):
    if mesh_directory() is None:
        pytest.skip("example-robot-data's HyQ meshes are not installed")
    html = replay_trace(run.trace, run.config, robot=leg, fps=5).static_html()
    drawn = objects(html)
    meshes = {path: obj for path, obj in drawn.items() if "/mesh_" in path}
    assert {p.rsplit("/", 1)[1] for p in meshes} == {f"mesh_{s.link}" for s in SKINS["hyq_leg"]}
    for obj in meshes.values():
        (geometry,) = obj["geometries"]
        assert geometry["format"] == "dae" and "<COLLADA" in geometry["data"]
    # the primitives of the meshed links are not drawn; the foot and the pivots still are
    names = {p.rsplit("/", 1)[1] for p in drawn}
    assert not any(n.startswith(("upper_leg_", "lower_leg_", "hip_assembly_")) for n in names)
    assert any(n.startswith("foot") for n in names)


def test_the_leg_stands_above_the_ground_grid(run, leg):
    html = replay_trace(run.trace, run.config, robot=leg, fps=5).static_html()
    lift = transforms(html)["/meshcat/hydftc"][2, 3]
    marker = clips(html)["/meshcat/hydftc/hyq_leg/reference_marker"]
    lowest = min(k["value"][2] for k in track(marker, ".position"))
    assert lift + lowest >= GROUND_CLEARANCE - 1e-9
    foot = next(c for c in commands(html) if c["type"] == "set_object"
                and c["path"].endswith("paths/actual"))
    data = foot["object"]["geometries"][0]["data"]["attributes"]["position"]["array"].data
    z = np.frombuffer(data, dtype=np.float32).reshape(-1, 3)[:, 2]
    assert lift + z.min() >= GROUND_CLEARANCE - 1e-6


def test_several_runs_side_by_side_share_one_animation(run, leg):
    other = run.replace(controller="bc2")
    runs = [Shown("proposed", run.trace, run.config, leg), Shown("bc2", other.trace,
                                                                 other.config, leg)]
    html = replay_runs(runs, fps=5).static_html()
    poses = transforms(html)
    assert poses["/meshcat/hydftc/run1"][0, 3] == 0.0
    assert poses["/meshcat/hydftc/run2"][0, 3] == SIDE_SPACING
    paths = clips(html)
    assert "/meshcat/hydftc/run1/reference_marker" in paths
    assert "/meshcat/hydftc/run2/reference_marker" in paths
    assert '"label": "proposed"' in html and '"label": "bc2"' in html
    overlaid = transforms(replay_runs(runs, fps=5, layout="overlay").static_html())
    assert overlaid["/meshcat/hydftc/run2"][0, 3] == 0.0
    with pytest.raises(ConfigError, match="layout = 'grid' is not one of side, overlay"):
        replay_runs(runs, layout="grid")


def test_overlay_shows_time_fault_states_and_the_colour_legend(run, leg):
    html = replay_trace(run.trace, run.config, robot=leg, fps=10, label="proposed").static_html()
    assert 'id="hydftc-time"' in html and 'id="hydftc-legend"' in html
    assert "P1 &minus; P2" in html and "viewer.animator.folder.open()" in html
    (blob,) = re.findall(r"const data = (\{.*?\});\n", html)
    data = json.loads(blob)
    (shown,) = data["runs"]
    assert shown["actuators"] == ["hip_cylinder", "knee_cylinder"]
    hip = shown["states"][0]
    assert len(hip) == round(DURATION * 10)
    # the hip leaks from 0.5 s (step fault): healthy before, leaking from then on
    assert set(hip[:5]) == {"0"} and set(hip[5:]) == {"1"}
    fault = replay_trace(run.trace, run.config, robot=leg, fps=10, color_by="fault")
    assert "healthy" in fault.window.overlay and "leaking" in fault.window.overlay


# --------------------------------------------------------------------------- escaping
HOSTILE = "</script><script>document.title='PWNED'</script><!--<script>&amp;\u2028\u2029\"'"
"""What a robot file or a record may hold: it ends a script, opens a comment, breaks JS lines."""


@pytest.mark.parametrize("value", [HOSTILE, {"label": HOSTILE, "runs": [HOSTILE, 1.5]},
                                   "</SCRIPT >", "\u00e9\u2028", "a\\<b"])
def test_script_json_has_nothing_a_script_element_reacts_to(value):
    text = script_json(value)
    assert json.loads(text) == value  # the same value to a JSON (and so a JavaScript) parser
    for unsafe in ("<", ">", "&", "\u2028", "\u2029"):
        assert unsafe not in text
    assert text.isascii()


def test_script_json_writes_the_unsafe_characters_as_u_escapes():
    assert script_json("</script>&") == '"\\u003c/script\\u003e\\u0026"'
    assert script_json("\u2028\u2029") == '"\\u2028\\u2029"'
    assert script_json(["a", 1]) == json.dumps(["a", 1])  # nothing else changes


def test_html_text_escapes_text_and_attribute_values():
    assert html_text("<b a=\"1\" b='2'>&amp;</b>") == (
        "&lt;b a=&quot;1&quot; b=&#x27;2&#x27;&gt;&amp;amp;&lt;/b&gt;")
    assert html_text(3.5) == "3.5" and html_text("hip_cylinder") == "hip_cylinder"


def test_a_hostile_label_and_title_reach_the_page_escaped(run, leg):
    vis = replay_runs([Shown(HOSTILE, run.trace, run.config, leg)],
                      static_visualizer(HOSTILE), fps=5)
    page = vis.static_html()
    plain = replay_trace(run.trace, run.config, robot=leg, fps=5).static_html()
    assert HOSTILE not in page and "PWNED'</script>" not in page and "<!--<script>" not in page
    assert page.count("</script>") == plain.count("</script>")  # no element ended early
    assert f"<title>{html_text(HOSTILE)}</title>" in page
    (blob,) = re.findall(r"const data = (\{.*?\});\n", page)
    assert json.loads(blob)["runs"][0]["label"] == HOSTILE  # shown as it is, as text


def camera_distance(html: str) -> float:
    """Distance of meshcat's default camera from its target [m], from the static commands."""
    (position,) = [c["value"] for c in commands(html) if c["type"] == "set_property"
                   and c["path"].endswith("/Cameras/default/rotated/<object>")]
    return float(np.linalg.norm(position))


def test_a_large_machine_is_seen_from_outside(run, leg):
    """The leg keeps the view it was framed for; the 8 m excavator's camera stands back."""
    leg_view = replay_trace(run.trace, run.config, robot=leg, fps=5).static_html()
    assert camera_distance(leg_view) == pytest.approx(CAMERA_DISTANCE, rel=1e-12)
    excavator = load_robot(REPO / "robots" / "excavator.urdf")
    time = np.linspace(0.0, 1.0, 11)
    q = np.tile(0.5 * (excavator.range_min + excavator.range_max), (11, 1))
    view = replay_positions(excavator, time, q, fps=5).static_html()
    reach = 0.8 * camera_distance(view) / CAMERA_DISTANCE  # the drawing's extent [m]
    assert 4.0 < reach < 15.0  # the machine's size, not the leg's


def test_replay_of_a_plain_position_array(tmp_path):
    time = np.linspace(0.0, 1.0, 101)
    q = np.column_stack([-0.2 + 0.3 * np.sin(2 * np.pi * time), 1.4 + 0.0 * time])
    path = replay_positions("hyq_leg", time, q, html=tmp_path / "q.html", fps=10)
    html = path.read_text(encoding="utf-8")
    hip = clips(html)["/meshcat/hydftc/hyq_leg/joints/hip_fe"]
    assert len(track(hip, ".quaternion")) == 11
    with pytest.raises(ConfigError, match=r"time has shape \(101,\) and q \(100, 2\)"):
        replay_positions("hyq_leg", time, q[:-1])
    with pytest.raises(hydftc.ModelError, match="'hyq_arm' is neither a file nor a shipped robot"):
        replay_positions("hyq_arm", time, q)


# --------------------------------------------------------------------------- live server
def _children(pid: int) -> list[int]:
    return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_live_server_listens_on_loopback_only_and_stops_on_sigterm(run, tmp_path):
    record = run.save(tmp_path / "run.h5")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen([sys.executable, "-m", "hydftc.cli", "replay", str(record),
                             "--fps", "5"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, text=True)
    try:
        for _ in range(200):
            line = proc.stderr.readline()
            if "serving the replay" in line or not line:
                break
        assert "serving the replay" in line, proc.stderr.read()
        (server,) = _children(proc.pid)
        addresses = listening(server)
        assert len(addresses) == 2  # the web server and the ZeroMQ socket
        assert all(a.split(":")[0] == "0100007F" for a in addresses), addresses  # 127.0.0.1
        proc.send_signal(SIGTERM)
        assert proc.wait(timeout=30) == 0
        for _ in range(100):
            if not Path(f"/proc/{server}").exists() or \
                    Path(f"/proc/{server}/stat").read_text().split()[2] == "Z":
                break
            time.sleep(0.1)
        else:
            pytest.fail(f"the meshcat server {server} outlived SIGTERM of its parent")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_another_host_is_warned_about(run, tmp_path, capsys, monkeypatch):
    import hydftc.cli.replay as module

    def interrupted(*args, **kwargs):
        assert kwargs["host"] == "0.0.0.0"
        raise KeyboardInterrupt

    monkeypatch.setattr(module, "load_run", lambda path: path)
    monkeypatch.setattr(module, "replay", interrupted)
    args = _parser().parse_args(["replay", "run.h5", "--host", "0.0.0.0"])
    assert args.handler(args) == 0
    assert "warning: the replay server listens on 0.0.0.0: anyone" in capsys.readouterr().err


@pytest.mark.slow
def test_html_of_the_30_s_figure_run_is_one_offline_file_under_5_mb(tmp_path):
    run = simulate(build_scenario(load_config(PAPER_FIG)), "proposed")
    path = export_html(run.trace, run.config, tmp_path / "fig.html", label="proposed")
    size = path.stat().st_size
    assert size < 5e6, f"{size / 1e6:.1f} MB"
    html = path.read_text(encoding="utf-8")
    assert "http://" not in html.split("<script>")[0]  # nothing fetched from a server
    assert not re.search(r'<script[^>]+src=|<link[^>]+href="http', html)


def test_a_valve_each_draws_each_cylinder_in_its_valve_colour(planar3_each):
    """Each twin's drawing reads its own valve's column (planar3_each: valves 1 and 2)."""
    drawn = [(cyl.name, cyl.actuator) for cyl in cylinder_drawings(planar3_each)]
    assert drawn == [("cylinder1", 0), ("cylinder2a", 1), ("cylinder2b", 2), ("cylinder3", 3)]


def test_twin_cylinders_are_both_drawn(planar3_twin):
    """Each cylinder of a valve group has its own drawing, coloured by its valve's pressures."""
    drawn = [(cyl.name, cyl.actuator) for cyl in cylinder_drawings(planar3_twin)]
    assert drawn == [("cylinder1", 0), ("cylinder2a", 1), ("cylinder2b", 1), ("cylinder3", 2)]
    left, right = (cyl for cyl in cylinder_drawings(planar3_twin) if cyl.actuator == 1)
    q = np.array([0.1, 1.0, 0.2])
    assert planar3_twin.frame_position("cyl2a_base", q)[1] == pytest.approx(0.03)
    assert planar3_twin.frame_position("cyl2b_base", q)[1] == pytest.approx(-0.03)
    assert left.barrel_length == right.barrel_length


def test_contact_force_is_drawn_as_an_arrow_at_its_frame(leg):
    """The shaft starts at the contact frame, points along F, the largest |F| 0.25 m long."""
    from hydftc.visualisation.replay import FORCE_ARROW_LENGTH

    rows = 3
    trace = allocate_trace(leg.n, rows, rows, contacts=1)
    trace.time[:] = [0.0, 0.1, 0.2]
    trace.position[:] = [-0.2, 1.4]
    trace.desired[:] = trace.position
    trace.pressure_cap[:], trace.pressure_rod[:] = 8e6, 4e6
    trace.contact_force[:] = [[0.0, 0.0, 100.0], [0.0, 0.0, 200.0], [60.0, 0.0, 80.0]]
    config = {"contact": [{"kind": "plane", "frame": "foot"}]}
    by_path = clips(replay_trace(trace, config, robot=leg, fps=10).static_html())
    shaft = by_path[f"/meshcat/hydftc/{leg.name}/contacts/contact0/shaft"]
    foot = leg.frame_position("foot", trace.position[0])
    scale = FORCE_ARROW_LENGTH / 200.0  # [m/N]
    for frame, force in enumerate(trace.contact_force):
        length = np.linalg.norm(force) * scale
        start, end = _segment_ends(shaft, frame, length)
        np.testing.assert_allclose(start, foot, atol=1e-9)
        np.testing.assert_allclose(end, foot + force * scale, atol=1e-9)
        assert track(shaft, ".scale")[frame]["value"][1] == pytest.approx(length)
