"""HyQ meshes for the replay of the reduced leg (`hydftc.visualisation.replay_meshes`)."""

import numpy as np
import pytest

from hydftc.visualisation import replay_meshes
from hydftc.visualisation.replay_meshes import (
    BASE_FROM_HYQ_HIP,
    LINK_FROM_HYQ_LEG,
    SKINS,
    mesh_directory,
    skins,
)


def test_mesh_transforms_follow_the_two_legs_geometry(leg):
    model = leg.model
    knee = model.jointPlacements[model.getJointId("knee_fe")].translation
    hip = model.jointPlacements[model.getJointId("hip_fe")].translation
    # example-robot-data: knee 0.35 m along the thigh's +x, HFE 0.08 m along the hip's +x
    np.testing.assert_allclose((LINK_FROM_HYQ_LEG @ [0.35, 0, 0, 1])[:3], knee, atol=1e-12)
    np.testing.assert_allclose((BASE_FROM_HYQ_HIP @ [0.08, 0, 0, 1])[:3], hip, atol=1e-12)
    # its hind legs turn about +z with our sign convention: +z is our joint axis (+y)
    np.testing.assert_allclose(LINK_FROM_HYQ_LEG[:3, 2], [0, 1, 0])
    # the hip-cylinder housing (its +z) points at our hip cylinder's base pivot (+x)
    base = leg.valve_actuators[0]
    pivot = model.frames[model.getFrameId(base.base_frame)].placement.translation
    direction = BASE_FROM_HYQ_HIP[:3, 2]
    assert direction @ pivot / np.linalg.norm(pivot) > 0.99
    for pose in (LINK_FROM_HYQ_LEG, BASE_FROM_HYQ_HIP):
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-15)
        assert np.linalg.det(pose[:3, :3]) == pytest.approx(1.0)


def test_skins_name_links_of_the_leg(leg):
    links = {frame.name for frame in leg.model.frames}
    for skin in SKINS["hyq_leg"]:
        assert skin.link in links and skin.mesh.endswith(".dae")
        assert skin.transform.shape == (4, 4)
        np.testing.assert_array_equal(skin.transform[3], [0, 0, 0, 1])


def test_installed_meshes_are_drawn_and_other_robots_keep_their_primitives():
    folder = mesh_directory()
    if folder is None:
        pytest.skip("example-robot-data's HyQ meshes are not installed")
    assert skins("hyq_leg") == tuple(s for s in SKINS["hyq_leg"] if (folder / s.mesh).is_file())
    assert len(skins("hyq_leg")) == 3
    assert skins("excavator") == ()


def test_without_the_meshes_every_robot_is_drawn_with_primitives(monkeypatch, tmp_path):
    monkeypatch.setattr(replay_meshes, "mesh_directory", lambda: None)
    assert skins("hyq_leg") == ()
    monkeypatch.setattr(replay_meshes, "mesh_directory", lambda: tmp_path)  # folder, no files
    assert skins("hyq_leg") == ()
