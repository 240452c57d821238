"""The paper's scenario: which resolved configs Tables 3-6 describe."""

import pytest
from short_scenarios import FAULT_EXAMPLES

from hydftc import load_config
from hydftc.paper import is_paper_scenario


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
