"""The built-in controllers and their settings (`hydftc.controllers.builtin`)."""

import numpy as np
import pytest

from hydftc.controllers.backstepping import (
    SWITCH_ALWAYS,
    SWITCH_COMPOSITE,
    SWITCH_NEVER,
    SWITCH_ON_DETECTION,
)
from hydftc.controllers.base import ControllerContext
from hydftc.controllers.builtin import (
    GAIN_UNITS,
    RATE_UNITS,
    BacksteppingController,
    bc2,
    bca,
    composite,
    detection_thresholds,
    law_state,
    law_work,
    per_joint_of_valve,
    per_valve,
    proposed,
)
from hydftc.core.errors import ConfigError


def settings_context(robot, **settings):
    """A context with only the robot and the settings (what the per-valve readers look at)."""
    return ControllerContext(robot, None, None, 1e-3, settings)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def context(paper_context):
    return paper_context


def test_per_valve_broadcasts_one_value_and_keeps_one_per_valve(planar3_each):
    assert len(planar3_each.valve_actuators) == 4
    values = per_valve(settings_context(planar3_each, gain=2.0), "gain", GAIN_UNITS)
    np.testing.assert_array_equal(values, [2.0] * 4)
    values = per_valve(settings_context(planar3_each, gain=[1, 2, 3, 4]), "gain", GAIN_UNITS)
    assert values.dtype == np.float64 and values.tolist() == [1.0, 2.0, 3.0, 4.0]
    assert values.flags.writeable  # a copy, not a read-only broadcast


def test_per_valve_lists_the_valves_and_their_units_of_a_wrong_length(planar3_twin):
    with pytest.raises(ConfigError, match=r"^controller\.detection_threshold has 2 values; "
                       r"allowed one, or one per valve \(3\): cylinder1 \[N/s\], valve2 "
                       r"\(cylinder2a, cylinder2b\) \[N/s\], cylinder3 \[N/s\]$"):
        detection_thresholds(settings_context(planar3_twin, detection_threshold=[1.0, 2.0]))


def test_units_cover_every_actuator_kind():
    assert set(RATE_UNITS) == set(GAIN_UNITS) == {"cylinder", "rotary", "motor"}


def test_per_joint_of_valve_gives_each_valve_its_joints_value(planar3_each, planar3):
    each = settings_context(planar3_each)
    np.testing.assert_array_equal(per_joint_of_valve(each, "controller.k3", [1.0, 2.0, 3.0]),
                                  [1.0, 2.0, 2.0, 3.0])  # cylinder2a, 2b both on joint 2
    one = settings_context(planar3)
    np.testing.assert_array_equal(per_joint_of_valve(one, "controller.k3", [1.0, 2.0, 3.0]),
                                  [1.0, 2.0, 3.0])
    with pytest.raises(ConfigError, match=r"controller\.k3 has 4 values; the robot has 3"):
        per_joint_of_valve(each, "controller.k3", [1.0, 2.0, 3.0, 4.0])


@pytest.mark.parametrize(("factory", "switch", "warm_start"), [
    (proposed, SWITCH_ON_DETECTION, False), (bc2, SWITCH_NEVER, False),
    (bca, SWITCH_ALWAYS, False), (composite, SWITCH_COMPOSITE, True),
])
def test_factories_set_the_switching_mode(context, factory, switch, warm_start):
    law = factory(context)
    assert isinstance(law, BacksteppingController)
    assert law.params.switch == switch and law.params.warm_start == warm_start
    assert law.compiled() == (law.params, law.state, law.work)


def test_a_fresh_law_has_not_started_and_reset_forgets(context):
    law = bc2(context)
    n = context.robot.n
    state = law_state(law.params, n)
    assert state.started[0] == 0.0 and state.switch.shape == (len(context.robot.valve_actuators),)
    u = law.step(0.0, np.zeros(n), np.full(n, 5e6), np.full(n, 5e6))
    assert u.shape == (n,) and np.all(np.isfinite(u))
    assert law.state.started[0] != 0.0
    law.reset()
    assert law.state.started[0] == 0.0
    work = law_work(law.params, n)
    assert work.matrix.shape == (n, n) and work.force.shape == (len(context.robot.valve_actuators),)
    estimates = law.estimates()
    assert all(value.shape == (n,) for value in estimates)
