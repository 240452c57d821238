"""The Gymnasium environment: its checker, spaces, errors, and the bc2 cross-check."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hydftc.core.errors import ConfigError
from hydftc.envs import ENV_ID, FaultDraw, HydraulicManipulatorEnv, Transition, tracking_reward
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario

DURATION = 0.02  # [s] short episodes: 20 actions of 1 ms
# The cross-check: the environment driven by bc2 in Python against `hydftc run --controller
# bc2` (compiled loop). The two run the same compiled plant and the same law's arithmetic; the
# python and compiled loops agree to round-off (tests/test_simulation_closed_loop.py: 1e-9).
CROSS_DURATION = 0.1  # [s]
CROSS_RTOL = 1e-9


def _windows(duration):
    return {"simulation.duration": duration, "metrics.healthy_window": [0.0, duration / 2],
            "metrics.faulty_window": [duration / 2, duration]}


def test_the_environment_passes_gymnasiums_checker():
    env = gymnasium.make(ENV_ID, episode_duration=DURATION, faults=FaultDraw(onset=(0.0, 0.01)))
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces_hold_the_valve_limits_and_what_a_controller_sees(leg):
    env = HydraulicManipulatorEnv("paper_fig", episode_duration=DURATION)
    n, n_v = leg.n, len(leg.valve_actuators)
    np.testing.assert_array_equal(env.action_space.low, [s.u_min for s in leg.valve_actuators])
    np.testing.assert_array_equal(env.action_space.high, [s.u_max for s in leg.valve_actuators])
    obs, info = env.reset(seed=0)
    assert obs.shape == (4 * n + 2 * n_v,) and env.observation_space.contains(obs)
    ref = env.scenario.reference  # one sinusoid per joint: q_d(0) = offset + a sin(phase), ...
    a, w, phase = ref.amplitude[:, 0], ref.omega[:, 0], ref.phase[:, 0]
    np.testing.assert_allclose(obs[n + 2 * n_v : 2 * n + 2 * n_v],
                               ref.offset + a * np.sin(phase), rtol=1e-15)
    np.testing.assert_allclose(obs[2 * n + 2 * n_v : 3 * n + 2 * n_v],
                               a * w * np.cos(phase), rtol=1e-15)
    x0 = env.scenario.initial_state  # no noise in paper_fig: q, P1, P2 measured exactly
    np.testing.assert_array_equal(obs[: n + 2 * n_v], np.r_[x0[:n], x0[2 * n : 2 * n + 2 * n_v]])
    assert info["time"] == 0.0


def test_the_reward_hook_sees_the_true_error_of_every_sample():
    seen = []

    def reward(transition: Transition) -> float:
        seen.append(transition)
        return 1.0

    env = HydraulicManipulatorEnv("paper_fig", episode_duration=DURATION, reward=reward)
    env.reset(seed=0)
    _, r, *_ = env.step(np.zeros(2))
    assert r == 1.0 and seen[0].error.shape == (5, 2)  # 1 ms / 0.2 ms samples, 2 joints
    np.testing.assert_array_equal(seen[0].error, env.trace.error[:5])
    assert seen[0].mean_square_error == pytest.approx(np.mean(env.trace.error[:5] ** 2),
                                                      rel=1e-12)
    env.reward_hook = tracking_reward
    _, r, *_ = env.step(np.zeros(2))
    assert r == pytest.approx(-np.mean(env.trace.error[5:10] ** 2), rel=1e-12)
    assert seen[0].time == pytest.approx(1e-3, rel=1e-12)


def test_episodes_draw_their_faults_from_the_seed():
    draw = FaultDraw(count=2, onset=(0.005, 0.015))
    env = HydraulicManipulatorEnv("paper_fig", episode_duration=DURATION, faults=draw)
    _, first = env.reset(seed=7)
    _, other = env.reset(seed=8)
    _, again = env.reset(seed=7)
    assert first["fault_entries"] == again["fault_entries"] != other["fault_entries"]
    assert len(first["fault_entries"]) == 2 and first["faults"].shape == (2,)
    assert all(0.005 <= e["onset"] <= 0.015 for e in first["fault_entries"])


def test_info_holds_the_true_fault_value_after_its_onset():
    draw = FaultDraw(types=("valve_bias",), onset=(0.004, 0.004), sizes={"valve_bias": (0.2, 0.2)})
    env = HydraulicManipulatorEnv("paper_fig", episode_duration=DURATION, faults=draw)
    _, info = env.reset(seed=0)
    assert info["faults"][0] == 0.0
    for _ in range(5):
        *_, info = env.step(np.zeros(2))
    assert info["faults"][0] == pytest.approx(0.2, rel=1e-12)  # a step from 4 ms on


def test_bad_options_name_the_argument():
    with pytest.raises(ConfigError, match=r"action_period = 0.0003 s must be a positive integer "
                                          r"multiple of simulation.controller_period = 0.0002 s"):
        HydraulicManipulatorEnv("paper_fig", action_period=3e-4, episode_duration=DURATION)
    with pytest.raises(ConfigError, match=r"FaultDraw.types: unknown fault type 'valve_leak'; "
                                          r"known: internal_leakage, .*pressure_sensor"):
        FaultDraw(types=("valve_leak",))
    with pytest.raises(ConfigError, match=r"FaultDraw.onset"):
        FaultDraw(onset=(2.0, 1.0))
    env = HydraulicManipulatorEnv("paper_fig", episode_duration=DURATION)
    with pytest.raises(gymnasium.error.ResetNeeded, match="reset"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    with pytest.raises(ConfigError, match=r"action of shape \(3,\): the environment takes 2 "
                                          r"valve commands \[V\]"):
        env.step(np.zeros(3))


def test_a_vector_of_environments_steps_together():
    envs = gymnasium.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync",
                              episode_duration=DURATION, faults=FaultDraw())
    obs, info = envs.reset(seed=3)
    assert obs.shape == (2, 12)
    obs, reward, *_ = envs.step(np.zeros((2, 2)))
    assert reward.shape == (2,) and np.all(reward <= 0.0)
    envs.close()


def test_driving_it_with_bc2_reproduces_hydftc_run(paper_config_path):
    """bc2 in Python at an action period of one controller period = `hydftc run -c bc2`."""
    env = HydraulicManipulatorEnv(paper_config_path, action_period=2e-4,
                                  overrides=_windows(CROSS_DURATION))
    obs, _ = env.reset(seed=0)
    law, n, n_v = env.controller("bc2"), 2, 2
    done, t = False, 0.0
    while not done:
        obs, _, terminated, done, info = env.step(
            law.step(t, obs[:n], obs[n : n + n_v], obs[n + n_v : n + 2 * n_v]))
        assert not terminated
        t = info["time"]
    run = run_closed_loop(build_scenario(load_config(paper_config_path,
                                                     _windows(CROSS_DURATION))), "bc2")
    assert run.backend == "compiled"
    for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command", "error"):
        a, b = getattr(run.trace, field), getattr(env.trace, field)
        np.testing.assert_allclose(b, a, rtol=CROSS_RTOL, atol=CROSS_RTOL * np.max(np.abs(a)),
                                   err_msg=field)


def test_any_robot_that_hydftc_run_takes_is_an_environment():
    """The excavator: a valve group of two cylinders, a motor on a continuous joint."""
    env = HydraulicManipulatorEnv("excavator", episode_duration=0.01)
    n, n_v = env.robot.n, len(env.robot.valve_actuators)
    assert (n, n_v) == (4, 4) and len(env.robot.all_actuators) == 5
    obs, _ = env.reset(seed=0)
    assert obs.shape == (4 * n + 2 * n_v,) and env.action_space.shape == (n_v,)
    obs, reward, terminated, truncated, _ = env.step(np.zeros(n_v))
    assert np.all(np.isfinite(obs)) and reward <= 0.0 and not terminated and not truncated
