"""Closed-loop runs of the paper's controllers: bounded tracking, fault detection, backends."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError, RegistryError
from hydftc.plant.integrator import RK4
from hydftc.simulation import build_scenario, loop_settings, run_closed_loop
from hydftc.simulation.config import load_config

SHORT = {
    "simulation.duration": 1.0,
    "metrics.healthy_window": [0.2, 0.5],
    "metrics.faulty_window": [0.5, 1.0],
}
SETTLE = 0.3  # [s] start-up transient excluded from the tracking bound
HEALTHY_BOUND_DEG = 1.0  # [deg] max |e| after SETTLE; measured 0.44 (proposed, bc2), 0.69 (bca)
FAULT_ONSET = 1.0  # [s]
FAULT_FINAL = 1.5e-9  # [m^3/(s sqrt(Pa))]
FAULT_DURATION = 5.0  # [s] identification needs ~3 s after the onset to settle
DETECTION_DEADLINE = 1.0  # [s] after the onset
IDENTIFICATION_BOUND = 0.10  # max rel. error of C_t_hat over the last second; measured 0.044


# planar3 and planar3_twin (tests/robots) on the paper's settings: 30 ms, a leak from 15 ms on
# the second joint's valve (planar3's cylinder2; planar3_twin's twin cylinders on valve2).
PLANAR3_RUN = {
    "simulation.duration": 0.03, "reference.offset": [0.0, 1.0, 0.0],
    "reference.amplitude": [0.2, 0.2, 0.2], "reference.period": [1.5, 1.5, 1.5],
    "disturbances.matched.amplitudes": [0.0], "disturbances.matched.periods": [1.0],
    "metrics.healthy_window": [0.0, 0.015], "metrics.faulty_window": [0.015, 0.03],
    "metrics.transient_window": 0.005, "controller.detection_ignore_until": 0.005,
}
PLANAR3_ONSET = 0.015  # [s]
# Of each signal's largest value. The equivalent's areas are a few ulps off the twins' sum, and
# the loop amplifies round-off (A21): measured 1e-14 at 30 ms, 7e-13 at 40 ms, 4e-12 at 50 ms.
TWIN_RTOL = 1e-12


def planar3_scenario(paper_config_path, name, valve):
    urdf = paper_config_path.parent.parent / "tests" / "robots" / f"{name}.urdf"
    return build_scenario(load_config(paper_config_path, {
        **PLANAR3_RUN, "robot.urdf": str(urdf),
        "faults": [{"actuator": valve, "profile": "step", "onset": PLANAR3_ONSET,
                    "final": 1e-9}]}))


@pytest.fixture(scope="module")
def short_scenario(paper_config_path):
    return build_scenario(load_config(paper_config_path, SHORT))


@pytest.fixture(scope="module")
def short_runs(short_scenario):
    return {name: run_closed_loop(short_scenario, name) for name in ("proposed", "bc2", "bca")}


@pytest.fixture(scope="module")
def fault_run(paper_config_path):
    config = load_config(paper_config_path, {
        "simulation.duration": FAULT_DURATION,
        "metrics.healthy_window": [0.5, FAULT_ONSET],
        "metrics.faulty_window": [FAULT_ONSET, FAULT_DURATION],
        "faults": [{"actuator": "hip_cylinder", "profile": "step", "onset": FAULT_ONSET,
                    "final": FAULT_FINAL}],
        "controller.detection_ignore_until": 0.5,
    })
    return run_closed_loop(build_scenario(config), "proposed")


@pytest.mark.parametrize("name", ["proposed", "bc2", "bca"])
def test_bounded_tracking_and_pressures(short_runs, short_scenario, name):
    result = short_runs[name]
    trace = result.trace
    assert result.backend == "compiled"
    assert trace.error.shape == (5000, 2) and np.all(np.isfinite(trace.error))
    settled = trace.error_time >= SETTLE
    worst = np.rad2deg(np.max(np.abs(trace.error[settled])))
    print(f"{name}: max |e| after {SETTLE} s = {worst:.3f} deg")
    assert worst < HEALTHY_BOUND_DEG
    act = short_scenario.plant.actuators
    tol = short_scenario.plant.pressure_tolerance
    for pressure in (trace.pressure_cap, trace.pressure_rod):
        assert np.all(np.isfinite(pressure))
        assert np.all(pressure >= act.return_pressure - tol)
        assert np.all(pressure <= act.supply_pressure + tol)
        # Once settled they stay inside [Pr, Ps] (the start-up transient dips below Pr: the hip's
        # P1 reaches about -1.2 MPa at t = 5 ms, within the tolerance).
        inside = pressure[trace.time >= SETTLE]
        assert np.all(inside >= act.return_pressure) and np.all(inside <= act.supply_pressure)
    # Healthy run: nothing detected, no leakage identified by the switching controllers.
    if name != "bca":
        assert np.all(trace.switch == 0.0)
        assert np.all(trace.leakage_estimate == 0.0)


def test_record_rows(short_runs):
    trace = short_runs["proposed"].trace
    np.testing.assert_allclose(trace.time, np.arange(1000) * 1e-3, atol=1e-12)
    np.testing.assert_allclose(trace.error[::5], trace.position - trace.desired, atol=0)
    assert short_runs["proposed"].config["simulation"]["duration"] == 1.0


def test_leakage_fault_detected_and_identified(fault_run):
    trace = fault_run.trace
    t = trace.time
    switched = np.flatnonzero(trace.switch[:, 0] == 1.0)
    assert switched.size > 0, "fault on hip_cylinder never detected"
    detected_at = t[switched[0]]
    delay = detected_at - FAULT_ONSET
    assert 0.0 <= delay <= DETECTION_DEADLINE
    assert np.all(trace.switch[switched[0]:, 0] == 1.0)  # latched
    assert np.all(trace.switch[:, 1] == 0.0)  # the healthy knee is never flagged
    assert np.all(trace.leakage_estimate[:, 1] == 0.0)
    last = t >= FAULT_DURATION - 1.0
    error = np.abs(trace.leakage_estimate[last, 0] - FAULT_FINAL) / FAULT_FINAL
    print(f"detection delay {delay * 1e3:.1f} ms; C_t_hat relative error over the last second: "
          f"max {error.max():.3f}, final {error[-1]:.3f}")
    assert np.all(trace.leakage_true[last, 0] == FAULT_FINAL)
    assert error.max() < IDENTIFICATION_BOUND


@pytest.mark.parametrize("valves", [{}, {"valve.model": "second_order",
                                          "controller.valve_model": "lag"}])
def test_compiled_and_python_backends_agree(paper_config_path, valves):
    config = load_config(paper_config_path, {
        "simulation.duration": 0.2, "metrics.healthy_window": [0.0, 0.1],
        "metrics.faulty_window": [0.1, 0.2], **valves,
    })
    scenario = build_scenario(config)
    compiled = run_closed_loop(scenario, "proposed", backend="compiled")
    python = run_closed_loop(scenario, "proposed", backend="python")
    assert (compiled.backend, python.backend) == ("compiled", "python")
    for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command",
                  "matched_estimate", "leakage_estimate", "switch"):
        a, b = getattr(compiled.trace, field), getattr(python.trace, field)
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.max(np.abs(a)), err_msg=field)
    np.testing.assert_allclose(python.trace.error, compiled.trace.error, rtol=1e-9, atol=1e-12)


def test_simulate_rejects_bad_requests(short_scenario):
    with pytest.raises(ConfigError, match=r"backend 'gpu' is not one of compiled, python"):
        run_closed_loop(short_scenario, "proposed", backend="gpu")
    with pytest.raises(RegistryError, match=r"Unknown controller 'bc3'.*Did you mean 'bc2'\?"):
        run_closed_loop(short_scenario, "bc3")


def test_loop_settings_require_integer_substeps(paper_config_path):
    config = load_config(paper_config_path, {"simulation.plant_step": 3e-5})
    with pytest.raises(ConfigError, match=r"controller_period = 0\.0002 s must be an integer "
                                          r"multiple of simulation\.plant_step = 3e-05 s"):
        loop_settings(config)
    settings = loop_settings(load_config(paper_config_path))
    assert (settings.substeps, settings.samples, settings.record_every) == (1, 500000, 5)
    assert settings.integration == (RK4, 2e-4, 2e-4, 1, 1e-6, 1e-6)  # A56: one step per sample


def _noisy_run(paper_config_path, seed, position_std=1e-4, pressure_std=2e4):
    config = load_config(paper_config_path, {
        "simulation.duration": 0.1, "metrics.healthy_window": [0.0, 0.05],
        "metrics.faulty_window": [0.05, 0.1], "noise.seed": seed,
        "noise.position_std": position_std, "noise.pressure_std": pressure_std,
    })
    return run_closed_loop(build_scenario(config), "proposed").trace


def test_measurement_noise_is_seeded(paper_config_path):
    first = _noisy_run(paper_config_path, seed=7)
    again = _noisy_run(paper_config_path, seed=7)
    other = _noisy_run(paper_config_path, seed=8)
    quiet = _noisy_run(paper_config_path, seed=7, position_std=0.0, pressure_std=0.0)
    np.testing.assert_array_equal(first.command, again.command)
    assert np.max(np.abs(first.command - other.command)) > 1e-3  # [V]
    assert np.max(np.abs(first.command - quiet.command)) > 1e-3
    # noise enters the measurements only: the true plant's error stays of the same size
    assert np.max(np.abs(first.error)) < 2 * np.max(np.abs(quiet.error)) + 1e-3


def test_the_compiled_loop_has_one_signature_for_every_robot(paper_config_path, tmp_path,
                                                              monkeypatch):
    """The loop's argument types do not depend on the robot: one compilation serves them all.

    A strided array in one robot's parameters and a contiguous one in another's (numba types
    layout) would compile the whole loop again, minutes on a new machine.
    """
    import numba
    from notebook_arm import ARM_URDF

    import hydftc.simulation.runner as runner

    (tmp_path / "arm1.urdf").write_text(ARM_URDF)
    one_joint = {"robot.urdf": str(tmp_path / "arm1.urdf"), "simulation.duration": 0.01,
                 "reference.offset": [0.0], "reference.amplitude": [0.3],
                 "reference.period": [2.0], "disturbances.matched.amplitudes": [0.0],
                 "disturbances.matched.periods": [1.0], "faults": [],
                 "metrics.healthy_window": [0.0, 0.005], "metrics.faulty_window": [0.005, 0.01],
                 "metrics.transient_window": 0.002}
    signatures = []

    def record_types(*arguments):
        signatures.append(tuple(numba.typeof(a) for a in arguments))
        return 0, 0, 0

    excavator = {"robot.urdf": str(paper_config_path.parent.parent / "robots" / "excavator.urdf"),
                 "reference.offset": [0.0, 0.2, -1.7, -0.7], "reference.amplitude": [0.1] * 4,
                 "reference.period": [12.0] * 4, "reference.phase": [0.0] * 4,
                 "valve.model": "second_order", "controller.valve_model": "lag",
                 **{key: value for key, value in one_joint.items()
                    if not key.startswith(("robot", "reference"))}}
    monkeypatch.setattr(runner, "run_compiled", record_types)
    # no cold compile of the parts of a loop that is not run (`compile_jobs` needs the real one)
    monkeypatch.setattr(runner, "compile_jobs", lambda loop, arguments: ())
    monkeypatch.setattr(runner, "compile_side_by_side", lambda loop, arguments, jobs: None)
    for changes in (SHORT, one_joint, excavator):
        runner.prepare(build_scenario(load_config(paper_config_path, changes)), "proposed")
    runner.prepare(planar3_scenario(paper_config_path, "planar3_twin", "valve2"), "proposed")
    runner.prepare(planar3_scenario(paper_config_path, "planar3_each", "cylinder2a"), "proposed")
    assert len(signatures) == 5 and len(set(signatures)) == 1  # valve groups, a valve each too


def test_per_valve_lists_have_one_value_per_valve(paper_config_path):
    import hydftc.simulation.runner as runner

    scenario = planar3_scenario(paper_config_path, "planar3_twin", "valve2")
    for key in ("identifier_gain", "detection_threshold"):
        config = {**scenario.config, "controller": {**scenario.config["controller"],
                                                     key: [1.0, 2.0, 3.0, 4.0]}}
        with pytest.raises(ConfigError, match=rf"controller.{key} has 4 values; allowed one, or "
                           r"one per valve \(3\): cylinder1 \[.*\], valve2 \(cylinder2a, "
                           r"cylinder2b\) \[.*\], cylinder3"):
            runner.prepare(scenario._replace(config=config), "proposed")


def test_per_valve_lists_name_each_valve_of_a_joint(paper_config_path):
    import hydftc.simulation.runner as runner

    scenario = planar3_scenario(paper_config_path, "planar3_each", "cylinder2a")
    config = {**scenario.config, "controller": {**scenario.config["controller"],
                                                 "detection_threshold": [1.0, 2.0, 3.0]}}
    with pytest.raises(ConfigError, match=r"controller.detection_threshold has 3 values; "
                       r"allowed one, or one per valve \(4\): cylinder1 \[N/s\], cylinder2a "
                       r"\[N/s\], cylinder2b \[N/s\], cylinder3 \[N/s\]$"):
        runner.prepare(scenario._replace(config=config), "proposed")


# A valve each (planar3_each): a step leak on one twin, 60 ms (45 ms after the onset). The
# thresholds are those `hydftc calibrate` would set from this healthy run: DEFAULT_MARGIN times
# each valve's largest healthy |x5_hat| after the start-up window (measured: 2.6e5, 5.8e4,
# 5.8e4, 2.4e4 N/s; the leaking twin's |x5_hat| then reaches 7.0e4 N/s, the other's 1.0e4).
EACH_DURATION = 0.06  # [s]


def test_a_leak_on_one_of_two_valve_each_twins_is_found_on_that_twin(paper_config_path):
    """Detected on cylinder2a only (delay measured 23 ms), its C_t_hat alone adapting."""
    from hydftc import simulate as simulate_run  # a RunResult, with its metrics
    from hydftc.studies.calibration import DEFAULT_MARGIN

    urdf = paper_config_path.parent.parent / "tests" / "robots" / "planar3_each.urdf"
    changes = {**PLANAR3_RUN, "robot.urdf": str(urdf), "simulation.duration": EACH_DURATION,
               "metrics.faulty_window": [PLANAR3_ONSET, EACH_DURATION]}
    healthy_config = load_config(paper_config_path, {**changes, "faults": []})
    healthy_scenario = build_scenario(healthy_config)
    trace = run_closed_loop(healthy_scenario, "bc2").trace
    watched = trace.time >= healthy_config["controller"]["detection_ignore_until"]
    rho = DEFAULT_MARGIN * np.max(np.abs(trace.matched_estimate[watched]), axis=0)  # (4,)
    config = load_config(paper_config_path, {
        **changes, "controller.detection_threshold": rho.tolist(),
        "faults": [{"actuator": "cylinder2a", "profile": "step", "onset": PLANAR3_ONSET,
                    "final": 1e-9}]})
    run = simulate_run(build_scenario(config, healthy_scenario.robot), "proposed")
    detection = run.metrics.faults.detection
    assert [d.actuator for d in detection] == ["cylinder1", "cylinder2a", "cylinder2b",
                                               "cylinder3"]
    assert [d.status for d in detection] == ["quiet", "detected", "quiet", "quiet"]
    assert 0.0 < detection[1].delay < EACH_DURATION - PLANAR3_ONSET
    assert [o.verdict for o in run.metrics.outcomes] == ["detected"]
    leakage = run.trace.leakage_estimate[-1]  # (4,) [m^3/(s sqrt(Pa))]
    assert leakage[1] > 0.0 and np.all(leakage[[0, 2, 3]] == 0.0)
    assert run.trace.leakage_true[-1].tolist() == [0.0, 1e-9, 0.0, 0.0]


def test_twin_cylinders_run_as_their_equivalent_cylinder(paper_config_path):
    """The closed loop on planar3_twin equals that on planar3 (its equivalent, A75) to 1e-12."""
    twin = run_closed_loop(planar3_scenario(paper_config_path, "planar3_twin", "valve2"),
                           "proposed")
    single = run_closed_loop(planar3_scenario(paper_config_path, "planar3", "cylinder2"),
                             "proposed")
    assert twin.actuator_names == ("cylinder1", "valve2", "cylinder3")
    for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command",
                  "matched_estimate", "leakage_estimate", "switch"):
        a, b = getattr(twin.trace, field), getattr(single.trace, field)
        np.testing.assert_allclose(a, b, rtol=0, atol=TWIN_RTOL * np.max(np.abs(b)),
                                   err_msg=field)


# The excavator's house turns past a full turn on its continuous slew joint: from 0 to
# 2 TURN_HALF_AMPLITUDE rad (> 2 pi) in half a period, peak rate pi A / T = 0.85 rad/s (the
# URDF's limit 1.2 rad/s), the other joints on the scenario's cycle, no fault.
TURN_HALF_AMPLITUDE = 3.5  # [rad]
TURN_PERIOD = 26.0  # [s] q_d(0) = 0, q_d(T / 2) = 7.0 rad
TURN_SETTLE = 3.0  # [s] start-up window excluded from the bound (the scenario's detector's)
TURN_BOUND = 3e-3  # [rad] max |e| of the slew after TURN_SETTLE (0.17 deg); measured 3.0e-4


def test_excavator_slew_turns_past_two_pi(paper_config_path):
    config_path = paper_config_path.parent / "excavator.toml"
    duration = TURN_PERIOD / 2
    config = load_config(config_path, {
        "simulation.duration": duration, "faults": [],
        "reference.offset": [TURN_HALF_AMPLITUDE, 0.2, -1.7, -0.7],
        "reference.amplitude": [TURN_HALF_AMPLITUDE, 0.3, 0.5, 0.8],
        "reference.period": [TURN_PERIOD, 12.0, 12.0, 12.0],
        "reference.phase": [-np.pi / 2, 0.0, 1.5708, 3.1416],
        "metrics.healthy_window": [TURN_SETTLE, duration],
        "metrics.faulty_window": [TURN_SETTLE, duration],
    })
    run = run_closed_loop(build_scenario(config), "proposed")
    slew = run.trace.position[:, 0]  # (R,) [rad]
    assert slew[-1] > 2 * np.pi and np.all(np.isfinite(run.trace.position))
    late = run.trace.error_time >= TURN_SETTLE  # (N,) controller samples
    assert np.max(np.abs(run.trace.error[late, 0])) < TURN_BOUND


# The excavator's boom valve group (two cylinders, one pressure pair) with a step leak: detected
# and identified on the group, no other alarm. 10 s: the scenario's detector ignores the first
# 3 s; measured detection 0.02 s after the onset, C_t_hat at 35 % of C_t 0.5 s after it, 80 % after
# 2 s, 95.1 % after 4 s (the end).
BOOM_ONSET = 6.0  # [s]
BOOM_LEAK = 2.5e-8  # [m^3/(s sqrt(Pa))] the scenario's final value
BOOM_DEADLINE = 1.0  # [s] after the onset
BOOM_IDENTIFICATION = 0.10  # rel. error of C_t_hat at the end


def test_excavator_boom_group_leak_is_detected_on_the_group(paper_config_path):
    config = load_config(paper_config_path.parent / "excavator.toml", {
        "simulation.duration": 10.0, "metrics.healthy_window": [3.0, BOOM_ONSET],
        "metrics.faulty_window": [BOOM_ONSET, 10.0], "metrics.transient_window": 2.0,
        "faults": [{"actuator": "boom_valve", "profile": "step", "onset": BOOM_ONSET,
                    "final": BOOM_LEAK}],
    })
    run = run_closed_loop(build_scenario(config), "proposed")
    assert run.actuator_names == ("slew_motor", "boom_valve", "stick_cylinder", "bucket_cylinder")
    switch = run.trace.switch  # (R, 4)
    assert not switch[:, [0, 2, 3]].any()  # no alarm on the other valves
    first = run.trace.time[np.argmax(switch[:, 1] > 0)]
    assert switch[:, 1].any() and BOOM_ONSET < first < BOOM_ONSET + BOOM_DEADLINE
    estimate = run.trace.leakage_estimate[:, 1]  # (R,) [m^3/(s sqrt(Pa))]
    assert abs(estimate[-1] / BOOM_LEAK - 1.0) < BOOM_IDENTIFICATION
    two_seconds = np.searchsorted(run.trace.time, BOOM_ONSET + 2.0)
    assert 0.5 < estimate[two_seconds] / BOOM_LEAK < estimate[-1] / BOOM_LEAK  # converging
