"""The paper's published tracking metrics as data (`hydftc.analysis.paper`)."""

import copy

import pytest
from short_scenarios import FAULT_EXAMPLES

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


def test_a_fault_on_a_joint_is_simply_not_the_papers_scenario(paper_config_path):
    config = load_config(paper_config_path, {"faults": [
        {"type": "position_sensor", "joint": "hip_fe", "onset": 40.0, "magnitude": 0.01}]})
    assert not is_paper_scenario(config)


def test_the_paper_config_is_the_paper_scenario(paper_config_path):
    assert is_paper_scenario(load_config(paper_config_path))


@pytest.mark.parametrize("fault_type", sorted(FAULT_EXAMPLES))
def test_an_added_fault_of_any_type_is_not_the_paper_scenario(paper_config_path, fault_type):
    """A fault besides the paper's two (a sensor fault has no actuator) is another scenario."""
    config = load_config(paper_config_path)
    extra = {**FAULT_EXAMPLES[fault_type], "onset": 50.0}
    changed = load_config(paper_config_path, {"faults": [*config["faults"], extra]})
    assert not is_paper_scenario(changed)


def test_sensor_faults_alone_are_not_the_paper_scenario(paper_config_path):
    sensor = {**FAULT_EXAMPLES["position_sensor"], "onset": 40.0}
    assert not is_paper_scenario(load_config(paper_config_path, {"faults": [sensor]}))


def test_the_paper_onsets_of_another_type_are_not_the_paper_scenario(paper_config_path):
    faults = [{**FAULT_EXAMPLES["external_leakage"], "actuator": name, "onset": onset}
              for name, onset in (("hip_cylinder", 40.0), ("knee_cylinder", 60.0))]
    assert not is_paper_scenario(load_config(paper_config_path, {"faults": faults}))


def test_old_form_leakage_faults_are_the_paper_scenario(paper_config_path):
    """Entries without ``type`` and with ``final`` (the older form) are leakage faults."""
    faults = [{"actuator": "hip_cylinder", "onset": 40.0, "final": 1.5e-9},
              {"actuator": "knee_cylinder", "onset": 60.0, "final": 0.7e-9}]
    assert is_paper_scenario(load_config(paper_config_path, {"faults": faults}))
