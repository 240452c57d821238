"""`HydraulicManipulatorEnv`: any robot and config `hydftc run` takes, as a Gymnasium environment.

The agent is the controller. Every action period (a whole number of controller periods) it
receives what a controller sees and returns the valve voltages, held over the period; the
environment runs the same sampled-data loop as `hydftc run` (`hydftc.simulation.stepper`), one
compiled call per step. An episode is one run of the config, its faults drawn from the
catalogue (`hydftc.envs.faults`) by the environment's seeded generator, or the config's own.

Observation (float64, SI): ``[q (n) [rad], P1 (n_v) [Pa], P2 (n_v) [Pa], q_d (n) [rad],
q_d' (n) [rad/s], q_d'' (n) [rad/s^2]]``: the measurements (with the config's noise and the
sensor faults) and the reference at the time of the next command. Action: the command u
(n_v,) [V], a Box within the valve limits (values outside are saturated, eq. 39).

Reward: by default ``-mean(e^2)`` [rad^2] over the controller samples of the step and the
joints, e = q - q_d the true tracking error at each sample (the metric of the paper's tables,
squared); a `reward` hook replaces it. ``info["faults"]`` holds the true value of each fault
at the end of the step and ``info["fault_entries"]`` the episode's faults: for evaluation
only, never for the policy (docs/assumptions.md A193).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from hydftc.compiler.handles import by_handle
from hydftc.compiler.jit import per_sample
from hydftc.controllers.base import Controller
from hydftc.controllers.registry import ControllerRegistry
from hydftc.controllers.registry import registry as default_registry
from hydftc.core.errors import ConfigError
from hydftc.diagnosers.base import DiagnoserContext
from hydftc.envs.faults import FaultDraw, draw_faults, inert_faults
from hydftc.faults.table import record_fault_values
from hydftc.model.robot import load_robot
from hydftc.plant.checks import STATUS_OK, describe_failure
from hydftc.scenario.reference import reference_at
from hydftc.simulation.config import load_config, resolve_faults
from hydftc.simulation.runner import compiled_diagnoser, controller_context, loop_parts
from hydftc.simulation.setup import Scenario, build_scenario
from hydftc.simulation.stepper import LoopState, advance, first_sample, loop_state
from hydftc.simulation.trace import Trace


class Transition(NamedTuple):
    """What a reward hook is given after each step.

    Its arrays are the environment's own: copy what you keep (`error` is a view of the
    episode's record).

    Attributes:
        time: Time at the end of the step [s].
        error: True tracking error q - q_d at each controller sample of the step (m, n) [rad].
        mean_square_error: Its mean over the samples and joints [rad^2].
        action: The command held over the step, saturated to the valve limits (n_v,) [V].
        observation: The observation returned with the step.
        fault_values: The true value of each fault at `time` (F,) [its unit].
    """

    time: float
    error: np.ndarray
    mean_square_error: float
    action: np.ndarray
    observation: np.ndarray
    fault_values: np.ndarray


RewardHook = Callable[[Transition], float]


def tracking_reward(transition: Transition) -> float:
    """The default reward: minus the mean squared true tracking error of the step [rad^2]."""
    return -transition.mean_square_error


class EnvState(NamedTuple):
    """What the environment's compiled step reads and writes (one handle).

    Attributes:
        loop: The loop's state (`hydftc.simulation.stepper.LoopState`).
        observation: The observation (n + 2 n_v + 3 n,).
        qd: Reference position at the next sample (n,) [rad].
        qd_dot: Its rate (n,) [rad/s].
        qd_ddot: Its acceleration (n,) [rad/s^2].
        fault_values: Each fault's true value at the next sample (F,).
        mean_square_error: The step's mean squared true tracking error (1,) [rad^2].
    """

    loop: LoopState
    observation: np.ndarray
    qd: np.ndarray
    qd_dot: np.ndarray
    qd_ddot: np.ndarray
    fault_values: np.ndarray
    mean_square_error: np.ndarray


@per_sample
def observe(state: EnvState, t: float) -> None:
    """The observation at t [s]: the measurements of the sample, the reference, the faults."""
    seen, obs = state.loop.seen, state.observation
    reference_at(state.loop.truth.reference, t, state.qd, state.qd_dot, state.qd_ddot)
    n = state.qd.shape[0]
    m = n + 2 * state.loop.buf.u.shape[0]  # q, P1, P2 (a supply-pressure sensor is not observed)
    for i in range(m):
        obs[i] = seen[i]
    for j in range(n):
        obs[m + j] = state.qd[j]
        obs[m + n + j] = state.qd_dot[j]
        obs[m + 2 * n + j] = state.qd_ddot[j]
    record_fault_values(state.loop.truth.plant.disturbances.faults, t, state.fault_values)


@per_sample
def env_reset(state: EnvState) -> None:
    """Measure sample 0 and observe it."""
    first_sample(state.loop)
    observe(state, 0.0)


@per_sample
def env_step(state: EnvState, k: int, count: int) -> tuple[int, int, int]:
    """Hold the command over samples k .. k + count - 1, then observe the next sample.

    Returns:
        (status, state index, samples done) of `advance`.
    """
    status, index, done = advance(state.loop, k, count)
    observe(state, done * state.loop.settings.period)
    error, total = state.loop.trace.error, 0.0
    for j in range(k, done):
        for i in range(error.shape[1]):
            total += error[j, i] * error[j, i]
    state.mean_square_error[0] = total / max(1, (done - k) * error.shape[1])
    return status, index, done


def controller_samples(action_period: float, period: float) -> int:
    """Controller samples per action period [-].

    Raises:
        ConfigError: If `action_period` [s] is not a positive whole multiple of the controller
            period `period` [s].
    """
    count = round(action_period / period)
    if count < 1 or not math.isclose(count * period, action_period, rel_tol=1e-9):
        raise ConfigError(
            f"action_period = {action_period} s must be a positive integer multiple of "
            f"simulation.controller_period = {period} s"
        )
    return count


class HydraulicManipulatorEnv(gym.Env):
    """A hydraulic manipulator under a policy, with faults from the catalogue.

    Args:
        config: A scenario config, as `hydftc run` takes it (a path or a shipped name).
        overrides: Dotted keys replacing config values, as ``--set`` does.
        action_period: Time between actions [s]: a whole multiple of the controller period.
        faults: How each episode's faults are drawn (`FaultDraw`); None keeps the config's.
        reward: Reward hook of a `Transition` (default `tracking_reward`).
        episode_duration: Simulated time per episode [s] (default: the config's duration); its
            metric windows become its halves unless `overrides` give them.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        config: str | Path = "paper_fig",
        overrides: Mapping[str, Any] | None = None,
        action_period: float = 1e-3,
        faults: FaultDraw | None = None,
        reward: RewardHook | None = None,
        episode_duration: float | None = None,
    ) -> None:
        self._path = config
        self._overrides = dict(overrides or {})
        if episode_duration is not None:  # metric windows inside it (the env uses none)
            d = float(episode_duration)
            self._overrides = {"simulation.duration": d, "metrics.healthy_window": [0.0, d / 2],
                               "metrics.faulty_window": [d / 2, d], **self._overrides}
        self.config = load_config(config, self._overrides)
        self.robot = load_robot(self.config["robot"]["urdf"])
        period = self.config["simulation"]["controller_period"]
        self.samples_per_action = controller_samples(action_period, period)
        self.action_period = action_period
        self.fault_draw = faults
        self.reward_hook = reward or tracking_reward
        n, valves = self.robot.n, self.robot.valve_actuators
        low = np.array([spec.u_min for spec in valves], dtype=float)
        high = np.array([spec.u_max for spec in valves], dtype=float)
        self.action_space = gym.spaces.Box(low, high, dtype=np.float64)
        size = 4 * n + 2 * len(valves)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), dtype=np.float64)
        self.fault_entries: list[dict] = list(self.config["faults"])
        self._state: EnvState | None = None

    def _episode_config(self) -> dict:
        """The config of the next episode: the faults drawn, or the config's own."""
        if self.fault_draw is None:
            return self.config
        self.fault_entries = draw_faults(self.fault_draw, self.robot, self.np_random)
        entries = self.fault_entries + inert_faults(self.robot)  # one kernel for all episodes
        return {**self.config, "faults": resolve_faults(entries, "episode faults")}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode: draw its faults, build the plant, observe sample 0."""
        super().reset(seed=seed)
        scenario = build_scenario(self._episode_config(), self.robot)
        settings, truth, trace, buf, x = loop_parts(scenario)
        diagnoser = compiled_diagnoser(  # the config's, recorded in env.trace; not observed
            scenario.config, DiagnoserContext(self.robot, truth.model, settings.period))
        n = self.robot.n
        state = EnvState(loop_state(truth, settings, diagnoser, trace, buf, x),
                         np.zeros(4 * n + 2 * buf.u.shape[0]), np.zeros(n), np.zeros(n),
                         np.zeros(n), np.zeros(len(scenario.faults)), np.zeros(1))
        self._faults = state.fault_values[: len(self.fault_entries)]  # the inert ones left out
        self._state, self._handle, self._k = state, by_handle(state), 0
        self._scenario = scenario
        env_reset(self._handle)
        return state.observation.copy(), self._info(0.0, self._faults)

    def step(self, action):
        """Hold `action` [V] over the action period; observation, reward, flags, info."""
        if self._state is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        loop = self._state.loop
        if np.shape(action) != loop.buf.u.shape:
            raise ConfigError(f"action of shape {np.shape(action)}: the environment takes "
                              f"{loop.buf.u.shape[0]} valve commands [V] (action_space)")
        loop.buf.u[:] = action
        k, samples = self._k, loop.settings.samples
        count = min(self.samples_per_action, samples - k)
        status, index, done = env_step(self._handle, k, count)
        self._k = done
        t = done * loop.settings.period
        observation = self._state.observation.copy()
        transition = Transition(t, loop.trace.error[k:done],
                                float(self._state.mean_square_error[0]), loop.buf.u,
                                observation, self._faults)
        reward = self.reward_hook(transition)
        info = self._info(t, self._faults)
        terminated = status != STATUS_OK
        if terminated:
            info["failure"] = self._failure(loop, status, index, t)
        return observation, reward, terminated, not terminated and done >= samples, info

    def _info(self, t: float, fault_values: np.ndarray) -> dict[str, Any]:
        """Evaluation only, never for a policy: the true faults' values at t [s]."""
        return {"time": t, "faults": fault_values.copy(), "fault_entries": self.fault_entries}

    def _failure(self, loop: LoopState, status: int, index: int, t: float) -> str:
        """The one-line reason the episode's state failed its checks."""
        robot = self.robot
        return describe_failure(
            loop.truth.plant, status, index, t, loop.x,
            tuple(a.name for a in robot.valve_actuators), robot.joint_names,
            tuple(a.name for a in robot.all_actuators),
        )

    def controller(self, name: str, registry: ControllerRegistry = default_registry) -> Controller:
        """A registered controller for this episode, to drive the environment from Python.

        It is made as `hydftc run` makes it (the episode's nominal model, reference, period
        and ``[controller]`` section); with an action period of one controller period,
        ``action = controller.step(t, q, P1, P2)`` runs the loop of ``hydftc run --backend
        python``. Call after `reset`.
        """
        state = self._state
        if state is None:
            raise gym.error.ResetNeeded("call reset() before controller()")
        return registry.make(name, controller_context(self._scenario, state.loop.truth,
                                                      state.loop.settings))

    @property
    def scenario(self) -> Scenario:
        """The current episode's scenario (its config, faults, plant description)."""
        if self._state is None:
            raise gym.error.ResetNeeded("call reset() before reading the scenario")
        return self._scenario

    @property
    def trace(self) -> Trace:
        """The current episode's record, as `hydftc run` keeps it (estimates NaN)."""
        if self._state is None:
            raise gym.error.ResetNeeded("call reset() before reading the trace")
        return self._state.loop.trace
