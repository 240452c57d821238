"""The paper's published tracking metrics as data (`hydftc.analysis.paper`)."""

import copy

import pytest

from hydftc.analysis.paper import (
    CONTROLLERS,
    FAULT_ONSETS,
    TABLE_NUMBERS,
    TABLE_TITLES,
    TABLES,
    is_paper_scenario,
    paper_value,
)
from hydftc.simulation.config import load_config


def test_every_table_has_every_controller_window_and_joint():
    assert set(TABLES) == set(TABLE_NUMBERS) == set(TABLE_TITLES)
    assert sorted(TABLE_NUMBERS.values()) == [3, 4, 5, 6]
    for metric, table in TABLES.items():
        assert tuple(table) == CONTROLLERS, metric
        for controller in CONTROLLERS:
            assert set(table[controller]) == {"healthy", "faulty"}
            for values in table[controller].values():
                assert len(values) == 2 and all(v > 0.0 for v in values)


@pytest.mark.parametrize(("metric", "controller", "window", "joint", "value"), [
    ("max", "proposed", "healthy", 0, 0.2383),  # Table 3
    ("max", "bc2", "faulty", 1, 1.8136),
    ("mean", "bca", "healthy", 1, 0.2455),  # Table 4
    ("std", "bc2", "faulty", 1, 0.5014),  # Table 5
    ("rmse", "proposed", "faulty", 1, 0.3066),  # Table 6
])
def test_printed_values(metric, controller, window, joint, value):
    assert paper_value(metric, controller, window, joint) == value


@pytest.mark.parametrize(("metric", "controller", "window", "joint"), [
    ("median", "proposed", "healthy", 0), ("max", "composite", "healthy", 0),
    ("max", "proposed", "transient", 0), ("max", "proposed", "healthy", 2),
    ("max", "proposed", "healthy", -1),
])
def test_cells_the_paper_has_not_are_none(metric, controller, window, joint):
    assert paper_value(metric, controller, window, joint) is None


def test_the_paper_tables_config_is_the_papers_scenario(paper_config_path):
    config = load_config(paper_config_path)
    assert is_paper_scenario(config)
    shorter = copy.deepcopy(config)
    shorter["simulation"]["duration"] = 50.0
    assert not is_paper_scenario(shorter)
    moved = copy.deepcopy(config)
    moved["metrics"]["faulty_window"] = [60.0, 100.0]
    assert not is_paper_scenario(moved)
    one_fault = copy.deepcopy(config)
    one_fault["faults"] = [f for f in config["faults"] if f["actuator"] != "knee_cylinder"]
    assert not is_paper_scenario(one_fault)
    assert {f["actuator"]: f["onset"] for f in config["faults"]} == FAULT_ONSETS


@pytest.mark.xfail(strict=True, reason="is_paper_scenario reads faults[k]['actuator'], which a "
                   "fault on a joint (position_sensor) does not have: KeyError after the run "
                   "in `hydftc run` and `hydftc compare`")
def test_a_fault_on_a_joint_is_simply_not_the_papers_scenario(paper_config_path):
    config = load_config(paper_config_path, {"faults": [
        {"type": "position_sensor", "joint": "hip_fe", "onset": 40.0, "magnitude": 0.01}]})
    assert not is_paper_scenario(config)
