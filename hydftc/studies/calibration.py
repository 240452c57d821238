"""Detection that calibrates itself: per-actuator thresholds and identifier gains for a robot.

`calibrate(path)` runs short healthy scenarios of a config and writes a TOML fragment the config
can include (``include = ["fragment.toml"]``, see `hydftc.simulation.config.load_config`):

1. ``runs`` healthy runs (no fault; the config's disturbances; measurement noise seeded per run)
   of BC2 on the config's own reference exactly as configured (docs/assumptions.md A132), whose
   matched observer gives the detector's input x5_hat without ever switching. Each lasts
   ``controller.detection_ignore_until`` plus `watch_time`, recorded at every controller sample.
2. Threshold of actuator i: ``margin`` times the largest |x5_hat_i| over every run after the
   detector's start-up window [N/s for a cylinder, N m/s for a rotary actuator].
3. Identifier gain of actuator i (docs/assumptions.md, rule of the identifier's rate):
   ``Gamma_i = IDENTIFIER_RATE / mean(f3_i^2)`` over the same runs, so that the identifier's
   rate Gamma f3^2 of eq. (24) is the paper's ~1 1/s whatever the actuator's size.
4. Checks on fresh data: the false-alarm rate of `proposed` with the calibrated settings on
   ``validation_runs`` new healthy runs (new noise seeds, the configured reference), and the
   detection delay of each of the config's faults (the reference faults), moved to
   `FAULT_AFTER_START` after the start-up window, one run per fault, with the alarms of every
   valve in that run: an alarm on another valve than the faulty one, or on any valve before
   the onset, is a false alarm of that valve (`Calibration.fault_run_alarms`).
"""

from __future__ import annotations

import datetime
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from hydftc import __version__
from hydftc.actuators.force_dynamics import leakage_regressor
from hydftc.analysis.metrics import SWITCH_ON
from hydftc.controllers.builtin import RATE_UNITS
from hydftc.controllers.names import BC2, PROPOSED
from hydftc.core.atomic import write_atomic
from hydftc.core.errors import ConfigError, SimulationError
from hydftc.faults import fault_types
from hydftc.model import Robot, load_robot
from hydftc.simulation import Scenario, build_scenario, run_closed_loop
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import SimulationOutput

#: Default number of healthy calibration runs [-].
DEFAULT_RUNS = 8
#: Default ratio of threshold to the largest healthy residual [-] (docs/assumptions.md).
DEFAULT_MARGIN = 3.0
#: Fresh healthy runs on which the false-alarm rate is measured [-].
VALIDATION_RUNS = 4
#: Reference periods watched after the detector's start-up window in every run [-]: two of
#: the config's slowest, so at least one full period of every drawn reference (PERIOD_SCALE);
#: never less than the slowest matched disturbance's period (the paper's leg: 3.0 s both).
WATCH_PERIODS = 2.0
#: Identifier rate Gamma f3^2 the gain is scaled to [1/s] (the paper's leg: about 1 1/s).
IDENTIFIER_RATE = 1.0
#: Reference faults start this long after the start-up window [s].
FAULT_AFTER_START = 0.5
#: Time between the f3 samples of the gain rule [s] (150 per reference period of 1.5 s).
REGRESSOR_SAMPLE_PERIOD = 0.01


class Calibration(NamedTuple):
    """What `calibrate` found.

    Attributes:
        config_path: The calibrated scenario file.
        actuators: Actuator names (n,).
        kinds: Actuator kinds, "cylinder" or "rotary" (n,).
        residual_max: Largest healthy |x5_hat| per actuator (n,) [N/s or N m/s].
        thresholds: margin * residual_max (n,) [N/s or N m/s].
        regressor_ms: mean f3^2 per actuator (n,) [(N sqrt(Pa)/m^3)^2].
        gains: IDENTIFIER_RATE / regressor_ms (n,) [m^6/(N^2 Pa s)].
        false_alarms: Fresh healthy runs with a detection, per actuator (n,) [-].
        validation_runs: Number of fresh healthy runs [-].
        delays: Actuator -> detection delay of its reference fault [s] (None: missed).
        fault_run_alarms: Per actuator (n,), the reference-fault runs in which it raised a
            false alarm: its switch on while the fault was on another actuator, or before the
            onset [-].
        fault_runs: Number of reference-fault runs [-].
        runs: Number of calibration runs [-].
        margin: Threshold margin [-].
        run_time: Simulated time of each run [s].
        wall_time: Wall-clock time of the whole calibration [s].
    """

    config_path: str
    actuators: tuple[str, ...]
    kinds: tuple[str, ...]
    residual_max: np.ndarray
    thresholds: np.ndarray
    regressor_ms: np.ndarray
    gains: np.ndarray
    false_alarms: np.ndarray
    validation_runs: int
    delays: dict[str, float | None]
    fault_run_alarms: np.ndarray
    fault_runs: int
    runs: int
    margin: float
    run_time: float
    wall_time: float


def watch_time(config: dict) -> float:
    """Time watched after the start-up window [s]: WATCH_PERIODS slowest reference periods."""
    reference = np.max(config["reference"]["period"])
    disturbance = np.max(config["disturbances"]["matched"]["periods"], initial=0.0)
    return float(max(WATCH_PERIODS * reference, disturbance))


def short_run_overrides(config: dict) -> dict[str, Any]:
    """Overrides of a short run: start-up window plus `watch_time`, every sample recorded."""
    start = float(config["controller"]["detection_ignore_until"])
    end = start + watch_time(config)
    period = config["simulation"]["controller_period"]
    return {"simulation.duration": end, "simulation.record_period": period,
            "metrics.healthy_window": [start, end], "metrics.faulty_window": [start, end]}


def healthy_run(path: str, base: dict, robot: Robot, k: int, seed: int, controller: str,
                extra: dict[str, Any]) -> tuple[Scenario, SimulationOutput]:
    """Healthy run number k of `controller`: the configured reference, seeded noise.

    Raises:
        SimulationError: If the run diverges; the message names the run and its seed.
    """
    rng = np.random.default_rng([seed, k])
    overrides = {**short_run_overrides(base), "faults": [],
                 "noise.seed": int(rng.integers(2**32)), **extra}
    config = load_config(path, overrides)
    scenario = build_scenario(config, robot)
    try:
        return scenario, run_closed_loop(scenario, controller)
    except SimulationError as err:
        raise SimulationError(
            f"{path}: healthy calibration run {k} (seed {seed}) diverged: {err}"
        ) from None


def watched_rows(result: SimulationOutput) -> np.ndarray:
    """Record rows at or after the detector's start-up window (R,) [bool]."""
    return result.trace.time >= result.config["controller"]["detection_ignore_until"]


def regressor_squares(scenario: Scenario, result: SimulationOutput) -> np.ndarray:
    """f3^2 per valve every REGRESSOR_SAMPLE_PERIOD over the watched record rows (m, n_v)."""
    trace, act = result.trace, scenario.model.actuators
    stride = max(1, round(REGRESSOR_SAMPLE_PERIOD / result.config["simulation"]["record_period"]))
    rows = np.flatnonzero(watched_rows(result))[::stride]
    out = np.empty((rows.size, len(scenario.robot.valve_actuators)))
    for r, row in enumerate(rows):
        c = scenario.robot.valve_positions(trace.position[row])  # (n_v,)
        for i in range(out.shape[1]):
            out[r, i] = leakage_regressor(act, i, c[i], trace.pressure_cap[row, i],
                                          trace.pressure_rod[row, i]) ** 2
    return out


def watchable(path: str, names: Sequence[str], residual: np.ndarray,
              regressor_ms: np.ndarray) -> None:
    """Stop unless every actuator has a positive finite residual and regressor.

    Raises:
        ConfigError: Naming the first actuator the detector cannot watch, and why.
    """
    for i, name in enumerate(names):
        if not (math.isfinite(residual[i]) and residual[i] > 0.0):
            raise ConfigError(
                f"{path}: actuator {name}: largest healthy |x5_hat| is {float(residual[i])!r}; the "
                "detector cannot watch it (need a positive finite residual after "
                "controller.detection_ignore_until)"
            )
        if not (math.isfinite(regressor_ms[i]) and regressor_ms[i] > 0.0):
            raise ConfigError(
                f"{path}: actuator {name}: mean f3^2 is {float(regressor_ms[i])!r} on the healthy "
                "runs; no pressure difference to identify a leakage from (need a positive value)"
            )


def calibrated_overrides(cal_thresholds: np.ndarray, gains: np.ndarray) -> dict[str, Any]:
    """The fragment's values as dotted-key overrides."""
    return {"controller.detection_threshold": cal_thresholds.tolist(),
            "controller.identifier_gain": gains.tolist()}


class FaultRun(NamedTuple):
    """What one reference-fault run showed.

    Attributes:
        actuator: The faulty actuator.
        delay: Its detection delay [s] (None: missed).
        false_alarms: Per actuator (n,): whether it alarmed though the fault was elsewhere, or
            before the onset [bool].
    """

    actuator: str
    delay: float | None
    false_alarms: np.ndarray


def detection_delay(path: str, base: dict, robot: Robot, k: int, extra: dict[str, Any],
                    names: Sequence[str]) -> FaultRun:
    """The config's fault k alone, moved after the start-up window: delay and every alarm.

    Raises:
        SimulationError: If the run diverges.
    """
    fault = dict(base["faults"][k])
    overrides = short_run_overrides(base)
    start, end = overrides["metrics.healthy_window"]
    fault["onset"] = start + FAULT_AFTER_START
    overrides.update({"metrics.healthy_window": [start, fault["onset"]],
                      "metrics.faulty_window": [fault["onset"], end]})
    config = load_config(path, {**overrides, "faults": [fault], **extra})
    try:
        result = run_closed_loop(build_scenario(config, robot), PROPOSED)
    except SimulationError as err:
        raise SimulationError(f"{path}: reference fault run {k} diverged: {err}") from None
    i = list(names).index(fault["actuator"])
    return fault_run(fault["actuator"], i, result.trace.time, result.trace.switch,
                     fault["onset"])


def fault_run(actuator: str, i: int, time: np.ndarray, switch: np.ndarray,
              onset: float) -> FaultRun:
    """The delay of actuator i's alarm after `onset` [s] and every valve's false alarm.

    Args:
        actuator: The faulty actuator's name.
        i: Its index.
        time: Record times (R,) [s].
        switch: The detector's flags (R, n_v) [0/1].
        onset: The fault's onset [s].
    """
    on = switch >= SWITCH_ON  # (R, n_v)
    before = time < onset  # (R,)
    elsewhere = np.arange(on.shape[1]) != i  # (n_v,)
    false_alarms = on[before].any(axis=0) | (on.any(axis=0) & elsewhere)
    mine = on[:, i] & ~before
    delay = float(time[np.argmax(mine)] - onset) if mine.any() else None
    return FaultRun(actuator, delay, false_alarms)


def healthy_statistics(path: str, base: dict, robot: Robot, runs: int,
                       seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Largest watched |x5_hat| (n_v,) and mean f3^2 (n_v,) per valve over `runs` BC2 runs.

    An actuator whose residual is never finite gets NaN (see `watchable`).
    """
    residual = np.full(len(robot.valve_actuators), np.nan)  # (n_v,)
    squares = []
    for k in range(runs):
        scenario, result = healthy_run(path, base, robot, k, seed, BC2, {})
        watched = np.abs(result.trace.matched_estimate[watched_rows(result)])  # (R, n)
        if watched.size:
            residual = np.fmax(residual, np.nanmax(watched, axis=0))
        squares.append(regressor_squares(scenario, result))
    return residual, np.concatenate(squares).mean(axis=0)


def calibrate(path: str | Path, runs: int = DEFAULT_RUNS, margin: float = DEFAULT_MARGIN,
              seed: int = 0, validation_runs: int = VALIDATION_RUNS) -> Calibration:
    """Calibrate the detector thresholds and identifier gains of a scenario file.

    Args:
        path: Scenario TOML file.
        runs: Healthy calibration runs (>= 1).
        margin: Threshold / largest healthy residual (> 1).
        seed: Seed of the drawn references and noise seeds.
        validation_runs: Fresh healthy runs for the false-alarm rate (>= 1).

    Raises:
        ConfigError: On a bad argument or an actuator the detector cannot watch.
        SimulationError: If a run diverges (the message names the run).
    """
    path = str(path)
    check_arguments(runs, margin, validation_runs)
    start = time.perf_counter()
    base = load_config(path)
    if base["reference"]["kind"] != "sinusoid":
        raise ConfigError(
            f"{path}: reference.kind = {base['reference']['kind']!r}; calibration watches "
            "the sinusoid's periods (reference.kind = \"sinusoid\")")
    robot = load_robot(base["robot"]["urdf"])
    names = tuple(a.name for a in robot.valve_actuators)
    residual, regressor_ms = healthy_statistics(path, base, robot, runs, seed)
    watchable(path, names, residual, regressor_ms)
    thresholds, gains = margin * residual, IDENTIFIER_RATE / regressor_ms  # (n,), (n,)
    extra = calibrated_overrides(thresholds, gains)
    alarms = np.zeros(len(names))
    for k in range(runs, runs + validation_runs):
        _, result = healthy_run(path, base, robot, k, seed, PROPOSED, extra)
        alarms += (result.trace.switch >= SWITCH_ON).any(axis=0)
    fault_runs = [detection_delay(path, base, robot, k, extra, names)
                  for k, fault in enumerate(base["faults"])
                  if fault_types.get(fault["type"]).leakage]  # what the detector watches
    delays = {f.actuator: f.delay for f in fault_runs}
    misplaced = np.sum([f.false_alarms for f in fault_runs], axis=0) if fault_runs \
        else np.zeros(len(names))
    return Calibration(
        path, names, tuple(a.kind for a in robot.valve_actuators), residual, thresholds,
        regressor_ms, gains, alarms, validation_runs, delays, misplaced, len(fault_runs),
        runs, margin,
        base["controller"]["detection_ignore_until"] + watch_time(base),
        time.perf_counter() - start,
    )


def check_arguments(runs: int, margin: float, validation_runs: int) -> None:
    """Raises ConfigError on a run count < 1 or a margin <= 1."""
    for name, value in (("--runs", runs), ("validation runs", validation_runs)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(
                f"calibrate: {name} = {value!r} is out of range; allowed integers >= 1"
            )
    if not (isinstance(margin, int | float) and math.isfinite(margin) and margin > 1.0):
        raise ConfigError(f"calibrate: --margin = {margin!r} is out of range; allowed (1, inf)")


def fragment_text(cal: Calibration) -> str:
    """The TOML fragment: the calibrated ``[controller]`` values, the evidence as comments."""
    units = [RATE_UNITS[k] for k in cal.kinds]
    per = ", ".join(f"{n} {r:.4g} {u}" for n, r, u in zip(cal.actuators, cal.residual_max, units,
                                                           strict=True))
    alarms = ", ".join(f"{n} {int(a)}/{cal.validation_runs}"
                       for n, a in zip(cal.actuators, cal.false_alarms, strict=True))
    misplaced = ", ".join(f"{n} {int(a)}/{cal.fault_runs}"
                          for n, a in zip(cal.actuators, cal.fault_run_alarms, strict=True))
    delays = ", ".join(f"{n} {'missed' if d is None else f'{d:.3f} s'}"
                       for n, d in cal.delays.items()) or "none (the config has no fault)"
    thresholds = ", ".join(f"{t:.6g}" for t in cal.thresholds)
    gains = ", ".join(f"{g:.6g}" for g in cal.gains)
    unit_note = ", ".join(f"{n} [{u}]" for n, u in zip(cal.actuators, units, strict=True))
    return "\n".join([
        f"# Detection calibrated by `hydftc calibrate {cal.config_path} --runs {cal.runs} "
        f"--margin {cal.margin:g}` (hydftc {__version__}, {datetime.date.today().isoformat()}).",
        "# Include it from the scenario: include = [\"<this file>\"] (its values override the",
        "# scenario's). Evidence:",
        f"# - {cal.runs} healthy runs of {cal.run_time:g} s (BC2, the config's reference, the "
        "first as given, the others about drawn offsets; seeded noise); largest |x5_hat|",
        f"#   after the start-up window: {per}",
        f"# - threshold = {cal.margin:g} x that; identifier gain = {IDENTIFIER_RATE:g} 1/s / "
        "mean f3^2 (docs/assumptions.md)",
        f"# - false alarms of `proposed` on {cal.validation_runs} fresh healthy runs: {alarms}",
        f"# - false alarms in the {cal.fault_runs} reference-fault runs (another valve's fault, "
        f"or before the onset): {misplaced}",
        f"# - detection delay of the config's faults (onset {FAULT_AFTER_START:g} s after the "
        f"start-up window): {delays}",
        f"# - wall time {cal.wall_time:.1f} s",
        "",
        "[controller]",
        f"detection_threshold = [{thresholds}]  # {unit_note}",
        f"identifier_gain = [{gains}]  # [m^6/(N^2 Pa s)]",
        "",
    ])


def write_fragment(cal: Calibration, out: str | Path) -> Path:
    """Write the fragment atomically; returns its path."""
    write_atomic(out, fragment_text(cal))
    return Path(out)


def summary_lines(cal: Calibration) -> list[str]:
    """What the command prints: one line per actuator, then the wall time."""
    lines = []
    for i, name in enumerate(cal.actuators):
        unit = RATE_UNITS[cal.kinds[i]]
        delay = cal.delays.get(name, "no reference fault")
        delay = "missed" if delay is None else (f"{delay:.3f} s" if isinstance(delay, float)
                                                else delay)
        lines.append(
            f"{name} ({cal.kinds[i]}): healthy |x5_hat| max {cal.residual_max[i]:.4g} {unit}, "
            f"threshold {cal.thresholds[i]:.4g} {unit}, identifier gain {cal.gains[i]:.4g} "
            f"m^6/(N^2 Pa s), false alarms {int(cal.false_alarms[i])}/{cal.validation_runs} "
            f"healthy and {int(cal.fault_run_alarms[i])}/{cal.fault_runs} fault runs, "
            f"detection delay {delay}"
        )
    lines.append(f"calibration took {cal.wall_time:.1f} s ({cal.runs} + {cal.validation_runs} "
                 f"healthy runs, {len(cal.delays)} fault runs of {cal.run_time:g} s)")
    return lines


__all__ = ["DEFAULT_MARGIN", "DEFAULT_RUNS", "Calibration", "calibrate",
           "fragment_text", "summary_lines", "write_fragment"]
