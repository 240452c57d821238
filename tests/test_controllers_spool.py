"""The controller's spool model (`controller.valve_model`): closed forms and the closed loop.

* The zero-order-hold lag and the lead against their closed forms (a step and a ramp).
* With tau = 0 ("static") every function returns the static valve's value to the bit.
* On the paper's leg with the plant's second-order spool (A73), "lag" tracks better than
  "static" (clearly for BCA, within 2 % for proposed, whose observer absorbs most of the spool)
  and the fault detector stays silent on a healthy run.
"""

import math

import numpy as np
import pytest

from hydftc.actuators.valve import ideal_valves
from hydftc.controllers.spool import (
    make_spool_model,
    spool_advance,
    spool_command,
    spool_seen,
    spool_time_constants,
)
from hydftc.core.errors import ConfigError
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

PERIOD = 2e-4  # [s] the paper's controller period
VALVES = ideal_valves(2)  # [valve] defaults: w_n = 1600 rad/s, zeta = 0.5
TAU = 2 * 0.5 / 1600.0  # [s] 2 zeta / w_n = 0.625 ms
LAG = make_spool_model("lag", VALVES, PERIOD)
STATIC = make_spool_model("static", VALVES, PERIOD)
# the kernels' pure-Python bodies (select is compiled): the formulas, without a compilation
ADVANCE, COMMAND, SEEN = spool_advance.py_func, spool_command.py_func, spool_seen.py_func


def test_time_constant_and_discretisation():
    np.testing.assert_allclose(spool_time_constants(VALVES), TAU, rtol=1e-15)
    a = math.exp(-PERIOD / TAU)
    np.testing.assert_allclose(LAG.decay, a, rtol=1e-15)
    np.testing.assert_allclose(LAG.lead_gain, a / (1 - a), rtol=1e-14)
    assert np.all(STATIC.time_constant == 0) and np.all(STATIC.decay == 0)
    assert np.all(STATIC.lead_gain == 0)


def test_lag_step_and_ramp_follow_the_closed_form():
    """tau x' = u - x at the samples, u held: a unit step gives 1 - e^(-t/tau) exactly."""
    k = np.arange(1, 41)
    t = k * PERIOD  # (40,) [s]
    step, ramp, x_step, x_ramp = [], [], 0.0, 0.0
    rate = 50.0  # [V/s]
    for j in range(40):
        x_step = ADVANCE(LAG, 0, 1.0, x_step)
        # a ramp sampled and held is a staircase: the closed form of the held ramp
        x_ramp = ADVANCE(LAG, 0, rate * j * PERIOD, x_ramp)
        step.append(x_step)
        ramp.append(x_ramp)
    np.testing.assert_allclose(step, 1 - np.exp(-t / TAU), rtol=1e-13)
    a = math.exp(-PERIOD / TAU)
    # staircase u_j = r j T: x_k = r T (k - 1 - a (1 - a^(k-1)) / (1 - a)) (sum of the ZOH steps)
    expected = rate * PERIOD * (k - 1 - a * (1 - a ** (k - 1)) / (1 - a))
    np.testing.assert_allclose(ramp, expected, rtol=1e-12, atol=1e-15)


def test_the_estimators_see_the_spool_the_held_command_reaches():
    assert SEEN(LAG, 0, 3.65, 1.0) == 1.0  # the model spool, not the command
    assert SEEN(STATIC, 0, 3.65, 1.0) == 3.65


def test_lead_brings_the_model_spool_to_a_step_and_a_ramp():
    """Deadbeat: the model spool reaches x_s* at the end of the sample; a ramp's lead is r tau_d."""
    a = math.exp(-PERIOD / TAU)
    x = 0.0
    u0 = COMMAND(LAG, 1, 1.0, x)
    assert u0 == pytest.approx(1 / (1 - a), rel=1e-14)  # 3.65 V for a 1 V step
    x = ADVANCE(LAG, 1, u0, x)
    assert x == pytest.approx(1.0, rel=1e-14)
    assert COMMAND(LAG, 1, 1.0, x) == pytest.approx(1.0, rel=1e-13)  # then it holds
    rate, x = 50.0, 0.0  # [V/s]
    for k in range(30):
        target = rate * k * PERIOD
        u = COMMAND(LAG, 1, target, x)
        x = ADVANCE(LAG, 1, u, x)
        assert x == pytest.approx(target, rel=1e-12, abs=1e-15)
    # tau_d = a T / (1 - a) = tau - T / 2 + T^2 / (12 tau) - ...: u = x* + tau dx*/dt, sampled
    assert u - target == pytest.approx(rate * a * PERIOD / (1 - a), rel=1e-9)
    assert a * PERIOD / (1 - a) == pytest.approx(TAU - PERIOD / 2 + PERIOD**2 / (12 * TAU),
                                                 rel=1e-4)


def test_static_gives_the_static_valve_to_the_bit():
    rng = np.random.default_rng(7)
    for u, x in rng.normal(0.0, 3.0, (100, 2)):
        assert COMMAND(STATIC, 0, u, x) == u
        assert SEEN(STATIC, 0, u, x) == u


def test_unknown_valve_model_is_refused(paper_config_path):
    with pytest.raises(ConfigError, match=r"paper_tables\.toml: controller\.valve_model = "
                       r"'second_order' is not allowed; one of 'static', 'lag'"):
        load_config(paper_config_path, {"controller.valve_model": "second_order"})
    with pytest.raises(ConfigError, match=r"controller\.valve_model = 'dynamic' is not allowed"):
        make_spool_model("dynamic", VALVES, PERIOD)


# The paper's leg with the plant's second-order spool: observers settled by 0.5 s, the
# detector armed from then on (the paper's 5 s start-up window would see nothing in 2 s).
SPOOL_RUN = {
    "simulation.duration": 2.0,
    "valve.model": "second_order",
    "controller.detection_ignore_until": 0.5,
    "metrics.healthy_window": [0.5, 2.0],
    "metrics.faulty_window": [1.0, 2.0],
}
SETTLED = 0.5  # [s]
# proposed keeps its matched observer, which absorbs most of the spool as a disturbance: "lag"
# gains little there (measured RMS after 0.5 s: 0.0306 -> 0.0304, 0.1887 -> 0.1864 deg); BCA
# has no observer in the loop and loses most to the spool (0.0687 -> 0.0609, 0.3977 -> 0.2855)
PROPOSED_MARGIN = 1.02  # [-] "lag" may not be worse than this times "static" for proposed


@pytest.fixture(scope="module")
def spool_runs(paper_config_path):
    runs, robot = {}, None
    for model in ("static", "lag"):
        config = load_config(paper_config_path, {**SPOOL_RUN, "controller.valve_model": model})
        scenario = build_scenario(config, robot)
        robot = scenario.robot
        for controller in ("proposed", "bca"):
            runs[model, controller] = run_closed_loop(scenario, controller)
    return runs


def settled_rms(run) -> np.ndarray:
    """RMS tracking error after SETTLED per joint (2,) [rad]."""
    late = run.trace.error_time >= SETTLED  # (N,) controller samples
    return np.sqrt(np.mean(run.trace.error[late] ** 2, axis=0))


@pytest.mark.parametrize("controller", ["proposed", "bca"])
def test_lag_tracks_better_than_static_on_the_spool_plant(spool_runs, controller):
    static, lag = (settled_rms(spool_runs[m, controller]) for m in ("static", "lag"))
    print(f"{controller}: RMS after {SETTLED} s [deg] static {np.rad2deg(static)}, "
          f"lag {np.rad2deg(lag)}")
    if controller == "bca":
        assert np.all(lag < static)
    else:
        assert np.all(lag < PROPOSED_MARGIN * static)


def test_detector_stays_silent_with_the_lag(spool_runs):
    trace = spool_runs["lag", "proposed"].trace
    assert np.all(trace.switch == 0.0) and np.all(trace.leakage_estimate == 0.0)
