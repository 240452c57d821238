"""The kinds of ``[reference]`` section (`hydftc.scenario.reference_kinds`), through the loader."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydftc.core.errors import ConfigError
from hydftc.core.resources import CONFIGS, resolve
from hydftc.scenario.reference import sampled
from hydftc.scenario.reference_kinds import reference_kinds
from hydftc.simulation.config import read_toml, resolve_config

JOINTS = ("hip", "knee")
#: The paper's scenario, whose ``[reference]`` each test replaces.
BASE = read_toml(resolve(CONFIGS, "paper_tables", ConfigError), "configuration")


def _section(reference, base=Path(".")):
    return resolve_config({**BASE, "reference": reference}, base, "test.toml")["reference"]


def test_without_kind_it_is_the_sinusoid_of_before():
    section = _section({"offset": [0.1, 1.0], "amplitude": 0.2, "period": 2.0})
    assert section["kind"] == "sinusoid"
    q, qd, _ = sampled(reference_kinds.build(section, JOINTS), [0.5])
    np.testing.assert_allclose(q[0], [0.1 + 0.2 * np.sin(np.pi / 2), 1.0 + 0.2], rtol=1e-15)
    np.testing.assert_allclose(qd[0], 0.0, atol=1e-15)


def test_multisine_sums_the_terms_of_each_joint():
    section = _section({"kind": "multisine", "offset": [0.0, 1.0], "terms": [
        {"joint": "knee", "amplitude": 0.1, "period": 1.0},
        {"joint": "hip", "amplitude": 0.2, "period": 2.0, "phase": 0.5},
        {"joint": "knee", "amplitude": 0.05, "period": 0.25},
    ]})
    t = np.array([0.1, 0.7])
    q = sampled(reference_kinds.build(section, JOINTS), t)[0]
    hip = 0.2 * np.sin(np.pi * t + 0.5)
    knee = 1.0 + 0.1 * np.sin(2 * np.pi * t) + 0.05 * np.sin(8 * np.pi * t)
    np.testing.assert_allclose(q, np.stack([hip, knee], axis=1), rtol=1e-14)


def test_a_term_of_an_unknown_joint_suggests_the_nearest():
    section = _section({"kind": "multisine", "offset": 0.0,
                        "terms": [{"joint": "kne", "amplitude": 0.1, "period": 1.0}]})
    with pytest.raises(ConfigError, match=r"^reference\.terms\[0\]\.joint = 'kne' is not a "
                                          r"joint of the robot; joints: hip, knee; did you mean "
                                          r"'knee'\?"):
        reference_kinds.build(section, JOINTS)


def test_waypoints_pass_through_their_positions():
    points = [{"time": 0.0, "position": [0.0, 1.0]}, {"time": 1.0, "position": [0.3, 1.2]},
              {"time": 2.0, "position": [0.1, 1.1]}]
    for interpolation in ("spline", "minimum_jerk"):
        section = _section({"kind": "waypoints", "interpolation": interpolation,
                            "waypoints": points})
        q = sampled(reference_kinds.build(section, JOINTS), [0.0, 1.0, 2.0, 9.0])[0]
        np.testing.assert_allclose(q, [p["position"] for p in points] + [[0.1, 1.1]],
                                   atol=1e-14)


def test_waypoints_out_of_time_order_name_the_entry():
    section = _section({"kind": "waypoints", "waypoints": [
        {"time": 0.0, "position": [0.0, 1.0]}, {"time": 2.0, "position": [0.3, 1.2]},
        {"time": 1.0, "position": [0.1, 1.1]}]})
    with pytest.raises(ConfigError, match=r"^reference\.waypoints\[2\]: time 1 s is not after "
                                          r"the previous sample's 2 s"):
        reference_kinds.build(section, JOINTS)


def test_a_waypoint_with_the_wrong_number_of_joints_is_named():
    section = _section({"kind": "waypoints", "waypoints": [
        {"time": 0.0, "position": [0.0, 1.0]}, {"time": 2.0, "position": 0.3}]})
    with pytest.raises(ConfigError, match=r"^reference\.waypoints\[1\]\.position has 1 values; "
                                          r"the robot has 2 joints"):
        reference_kinds.build(section, JOINTS)


def test_a_table_is_read_relative_to_the_config_and_interpolated(tmp_path):
    t = np.linspace(0.0, 2.0, 41)
    pd.DataFrame({"time": t, "hip": 0.1 * t**2, "knee": 1.0 - 0.1 * t}).to_csv(
        tmp_path / "ref.csv", index=False)
    section = _section({"kind": "table", "file": "ref.csv"}, tmp_path)
    q = sampled(reference_kinds.build(section, JOINTS), t)[0]
    np.testing.assert_allclose(q, np.stack([0.1 * t**2, 1.0 - 0.1 * t], axis=1), atol=1e-13)


def test_a_table_with_non_increasing_time_names_the_file_and_the_row(tmp_path):
    (tmp_path / "ref.csv").write_text("time,hip,knee\n0,0,1\n1,0,1\n1,0,1\n")
    section = _section({"kind": "table", "file": "ref.csv"}, tmp_path)
    with pytest.raises(ConfigError, match=r"ref\.csv: row 2 \(after the header\): time 1 s is "
                                          r"not after the previous sample's 1 s"):
        reference_kinds.build(section, JOINTS)


def test_keys_of_another_kind_are_refused():
    with pytest.raises(ConfigError, match=r"^test\.toml: unknown key reference\.offset; valid "
                                          r"keys: kind, file, time_column, interpolation"):
        _section({"kind": "table", "file": "ref.csv", "offset": 0.0})
    with pytest.raises(ConfigError, match=r"^test\.toml: reference\.kind: unknown reference kind "
                                          r"'tabel'; known: .*did you mean 'table'\?"):
        _section({"kind": "tabel", "file": "ref.csv"})
