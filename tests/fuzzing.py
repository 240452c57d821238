"""Shared pieces of the property-based robustness tests (importable: tests/ is on sys.path).

An outcome is "accepted" (loaded, and simulated where it was), "rejected" (a HydftcError with a
one-line message) or "other" (any other exception: the test fails on it). `Tally` counts them
per test module; the module's last test checks and prints the counts.
"""

from __future__ import annotations

import copy
import datetime
from collections import Counter
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from hydftc.analysis.metrics import run_metrics
from hydftc.core.errors import HydftcError
from hydftc.simulation import build_scenario, loop_settings, run_closed_loop
from hydftc.simulation.config import resolve_config

REPO = Path(__file__).parent.parent
PAPER_TABLES = REPO / "configs" / "paper_tables.toml"

#: Every fuzz run lasts this long [s] (the issue's 0.05 s simulation).
SIM_DURATION = 0.05
#: A 0.05 s scenario of the paper's tables: both windows, one fault onset inside.
SHORT = {
    "simulation.duration": SIM_DURATION,
    "metrics.healthy_window": [0.0, 0.02],
    "metrics.faulty_window": [0.02, 0.05],
    "metrics.transient_window": 0.01,
    "controller.detection_ignore_until": 0.01,
    "faults": [{"actuator": "hip_cylinder", "profile": "step", "onset": 0.02, "final": 1.5e-9}],
}
#: Most plant RK4 steps a simulated example may take (cost bound: ~0.1 s of compiled loop).
MAX_PLANT_STEPS = 100_000

#: Deterministic (seeded by the test's name) and without a local example database.
FUZZ = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

#: Values of every TOML type that a field of another type must refuse.
ODD_VALUES = st.one_of(
    st.just(float("nan")), st.just(float("inf")), st.just(-float("inf")),
    st.just(True), st.just(10**30), st.just(-(10**30)), st.just(""), st.just("1.0"),
    st.text(max_size=8), st.just([]), st.just([[1.0]]), st.just({"a": 1.0}), st.just({}),
    st.just(datetime.date(2026, 1, 1)), st.just(datetime.time(12, 0)),
    st.lists(st.floats(allow_nan=True), max_size=4), st.floats(allow_nan=True),
    st.integers(-(10**6), 10**6),
)


class Tally:
    """Outcome counts of one test module."""

    def __init__(self) -> None:
        self.counts: Counter[str] = Counter()

    def rejected(self, err: HydftcError, key: str = "rejected") -> None:
        """Count a clear rejection under `key`; its message must be one line."""
        message = str(err)
        assert message and "\n" not in message, repr(message)
        assert "Traceback" not in message
        self.counts[key] += 1

    def report(self, what: str) -> str:
        """One line of counts."""
        c = self.counts
        return (f"{what}: generated {c['generated']}, accepted {c['accepted']}, rejected with a "
                f"clear error {c['rejected']}, other exceptions {c['other']}; simulated "
                f"{c['simulated'] + c['sim_rejected']} of the accepted for {SIM_DURATION} s: "
                f"{c['simulated']} ran, {c['sim_rejected']} stopped with a clear error")


def plant_steps(config: dict) -> int:
    """RK4 steps of a run of `config` [-]."""
    settings_ = loop_settings(config)
    return settings_.samples * settings_.substeps


def shortened(config: dict, base: Path) -> dict | None:
    """`config` lasting at most SIM_DURATION, re-validated; None if that makes it invalid."""
    if config["simulation"]["duration"] <= SIM_DURATION:
        return config
    short = copy.deepcopy(config)
    short["simulation"]["duration"] = SIM_DURATION
    try:
        return resolve_config(short, base, "shortened")
    except HydftcError:
        return None


def simulate_briefly(config: dict, controller: str, tally: Tally) -> None:
    """Build, simulate and evaluate `config` (a valid, short one); count the outcome."""
    try:
        scenario = build_scenario(config)
        result = run_closed_loop(scenario, controller)
        run_metrics(result.trace, config, [a.name for a in scenario.robot.valve_actuators])
    except HydftcError as err:
        tally.rejected(err, "sim_rejected")
        return
    tally.counts["simulated"] += 1


def affordable(config: dict) -> bool:
    """Whether a run of `config` takes at most MAX_PLANT_STEPS (False if its timing is invalid:
    `run_closed_loop` then refuses it, which `simulate_briefly` checks on other examples)."""
    try:
        return plant_steps(config) <= MAX_PLANT_STEPS
    except HydftcError:
        return True
