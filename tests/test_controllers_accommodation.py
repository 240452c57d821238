"""diagnose_accommodate: BC2 to the bit without an isolated fault; known answers after isolation."""

import numpy as np
import pytest

from hydftc.controllers import check_controller, registry
from hydftc.controllers.accommodation import (
    FADE_TIME,
    HOLD,
    INTERNAL,
    NONE,
    SENSOR_BIAS,
    AccommodatingController,
    accommodation_params,
    current_action,
)
from hydftc.controllers.builtin import bc2
from hydftc.controllers.conformance import sample_measurements
from hydftc.controllers.names import DIAGNOSE_ACCOMMODATE
from hydftc.diagnosers.alarms import (
    LOCATION,
    MAGNITUDE,
    MODE,
    MODES,
    TIME,
    TYPE,
    location_code,
    type_code,
)
from hydftc.simulation import build_scenario
from hydftc.simulation.config import load_config


@pytest.fixture(scope="module")
def context(paper_context):
    return paper_context


def set_alarm(controller, kind, place, magnitude, mode="", faded_in=True):
    """Preset the law's own alarm (as its bank writes it after isolation), faded in or not."""
    alarm = controller.memory.alarm
    alarm[TIME] = 0.0
    alarm[TYPE] = type_code(kind)
    alarm[LOCATION] = -1.0 if place is None else location_code(controller.robot, place)
    alarm[MODE] = MODES.index(mode)
    alarm[MAGNITUDE] = magnitude
    if faded_in:
        controller.memory.held[:] = alarm
        controller.memory.weight[0] = 1.0


def test_registered_and_conforming(context):
    assert DIAGNOSE_ACCOMMODATE in registry.names()
    assert isinstance(registry.make(DIAGNOSE_ACCOMMODATE, context), AccommodatingController)
    check_controller(DIAGNOSE_ACCOMMODATE, context)


def test_no_alarm_and_unknown_give_bc2_to_the_bit(context):
    data = sample_measurements(context, 30)
    plain, silent, unknown = bc2(context), registry.make(DIAGNOSE_ACCOMMODATE, context), \
        registry.make(DIAGNOSE_ACCOMMODATE, context)
    set_alarm(unknown, "unknown", None, np.nan)
    for t, q, p1, p2 in data:
        u = plain.step(t, q, p1, p2)
        assert np.array_equal(silent.step(t, q, p1, p2), u)
        assert np.array_equal(unknown.step(t, q, p1, p2), u)
    assert unknown.memory.active[0] == NONE


def test_an_isolated_pressure_sensor_bias_is_removed_from_what_the_law_sees(context):
    bias = 1.6e6  # [Pa] the catalogue's large bias, on the knee's cap sensor
    data = sample_measurements(context, 30)
    plain, ours = bc2(context), registry.make(DIAGNOSE_ACCOMMODATE, context)
    set_alarm(ours, "pressure_sensor", "knee_cylinder cap", bias, "bias")
    for t, q, p1, p2 in data:
        faulty = p1.copy()
        faulty[1] += bias
        seen = faulty.copy()
        seen[1] -= bias  # what the virtual sensor gives: the same float operations
        u = ours.step(t, q, faulty, p2)
        assert ours.memory.active[0] == SENSOR_BIAS
        assert np.array_equal(ours.memory.p1, seen)
        np.testing.assert_allclose(seen, p1, rtol=1e-12)
        assert np.array_equal(u, plain.step(t, q, seen, p2))


def test_a_valve_gain_loss_divides_the_knee_command_only(context):
    data = sample_measurements(context, 10)
    plain, ours = bc2(context), registry.make(DIAGNOSE_ACCOMMODATE, context)
    set_alarm(ours, "valve_gain_loss", "knee_cylinder", 0.5)
    act = context.model.actuators
    for t, q, p1, p2 in data:
        u = plain.step(t, q, p1, p2)
        got = ours.step(t, q, p1, p2)
        assert got[0] == u[0]
        assert got[1] == min(max(u[1] / 0.5, act.u_min[1]), act.u_max[1])


def test_a_new_verdict_fades_in_and_an_unknown_one_fades_it_out(context):
    data = sample_measurements(context, 12)
    ours = registry.make(DIAGNOSE_ACCOMMODATE, context)
    set_alarm(ours, "valve_bias", "knee_cylinder", 0.2, faded_in=False)
    step = context.period / FADE_TIME
    for k, (t, q, p1, p2) in enumerate(data[:6]):
        ours.step(t, q, p1, p2)
        assert ours.memory.weight[0] == pytest.approx(min(1.0, k * step))  # held at k = 0
    set_alarm(ours, "unknown", None, np.nan, faded_in=False)
    for t, q, p1, p2 in data[6:]:
        before = ours.memory.weight[0]
        ours.step(t, q, p1, p2)
        assert ours.memory.weight[0] == pytest.approx(max(0.0, before - step))


def test_codes_map_to_valves_chambers_and_supplies(context):
    robot = context.robot
    acc = accommodation_params(robot, context.period)
    rod = location_code(robot, "knee_cylinder rod")
    assert (acc.location_valve[rod], acc.location_chamber[rod]) == (1, 1)
    assert acc.location_valve[location_code(robot, "hip_cylinder")] == 0
    assert acc.location_supply[location_code(robot, "supply main")] == 0
    alarm = np.full(9, np.nan)
    assert current_action(acc, alarm) == NONE
    alarm[[TYPE, LOCATION, MODE, MAGNITUDE]] = type_code("internal_leakage"), 0, 0, 1e-9
    assert current_action(acc, alarm) == INTERNAL
    alarm[[TYPE, MODE]] = type_code("pressure_sensor"), MODES.index("stuck")
    assert current_action(acc, alarm) == NONE
    alarm[[TYPE, MODE]] = type_code("position_sensor"), MODES.index("bias")
    assert current_action(acc, alarm) == NONE
    alarm[[TYPE, LOCATION, MODE, MAGNITUDE]] = type_code("position_sensor"), \
        location_code(robot, "knee_fe"), MODES.index("stuck"), np.nan
    assert current_action(acc, alarm) == HOLD


def test_a_stuck_position_sensor_holds_its_joint_valves_at_null(context):
    data = sample_measurements(context, 5)
    plain, ours = bc2(context), registry.make(DIAGNOSE_ACCOMMODATE, context)
    set_alarm(ours, "position_sensor", "knee_fe", np.nan, "stuck")
    for t, q, p1, p2 in data:
        u = plain.step(t, q, p1, p2)
        got = ours.step(t, q, p1, p2)
        assert got[0] == u[0] and got[1] == 0.0


@pytest.mark.slow
def test_in_the_compiled_loop_a_cap_sensor_bias_is_isolated_and_removed(paper_config_path, leg):
    """Knee cap sensor +1.6 MPa at 0.5 s: bc2's run until the law's first alarm, then better.

    The loop's diagnoser (residual_bank, an observer) sees what the law's own bank sees, so its
    recorded alarm is the law's.
    """
    from hydftc.diagnosers.alarms import decode_alarms
    from hydftc.simulation import run_closed_loop

    onset, end = 0.5, 3.5  # [s]
    config = load_config(paper_config_path, {
        "simulation.duration": end, "noise.position_std": 1e-4, "noise.pressure_std": 2e4,
        "disturbances.matched.amplitudes": [0.0, 0.0], "diagnosis.diagnoser": "residual_bank",
        "metrics.healthy_window": [0.1, onset], "metrics.faulty_window": [onset, end],
        "faults": [{"type": "pressure_sensor", "actuator": "knee_cylinder", "chamber": "cap",
                    "mode": "bias", "profile": "step", "onset": onset, "magnitude": 1.6e6}],
    })
    runs = {name: run_closed_loop(build_scenario(config, leg), name).trace
            for name in ("bc2", DIAGNOSE_ACCOMMODATE)}
    alarms = [a for a in decode_alarms(leg, runs[DIAGNOSE_ACCOMMODATE].alarm) if a.isolated]
    assert alarms and (alarms[-1].fault_type, alarms[-1].location) == \
        ("pressure_sensor", "knee_cylinder cap")
    t = runs["bc2"].error_time
    before = t < alarms[0].time
    assert np.array_equal(runs["bc2"].error[before], runs[DIAGNOSE_ACCOMMODATE].error[before])
    late = t >= alarms[0].time + 2 * FADE_TIME  # [s] faded in
    assert late.sum() > 100

    def knee_rms(trace):
        return float(np.sqrt(np.mean(trace.error[late, 1] ** 2)))

    assert knee_rms(runs[DIAGNOSE_ACCOMMODATE]) < 0.8 * knee_rms(runs["bc2"])
