"""Issue 15's speed targets against the build they were stated on, measured side by side.

`python benchmarks/against_baseline.py [--baseline REV] [--repeats N]` (a script, not a test).

The issue states its targets as figures of one machine on one day: "the paper's 100 s run at a
real-time factor of about 48-51", "the example study at about 260 runs per minute", "the first
run compiles for 40-50 s", i.e. the README figures of commit 4a8b2fe (the default baseline). A
shared VM's speed changes several-fold between days, so this script exports the baseline with
`git archive` and measures both builds in one run, alternating, each with its own defaults and
its own warm caches:

- ``paper run``: the paper's 100 s run (configs/paper_tables.toml, proposed), real-time factor,
  best of N warm runs, in one process per build;
- ``compare``: `hydftc compare configs/paper_tables.toml`, warm, start-up included, best of N;
- ``study``: the 378-run example study (configs/sweep_leakage.toml), runs per minute;
- ``cold``: a 0.01 s run on empty numba and hydftc caches: the first run on a new machine.

It prints each figure for both builds, their ratio, and the issue's target as the same ratio
to the baseline (e.g. a real-time factor of 100 against the baseline's 49.4 is 2.02 times the
baseline), so a target is judged on the machine of the day. The absolute targets are printed too.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BASELINE = "4a8b2fe"  # the build whose README figures issue 15 quotes
# (measure, baseline figure the issue quotes, target, "higher" or "lower" is better)
TARGETS = (
    ("paper run RTF", 49.4, 100.0, "higher"),  # README of 4a8b2fe: median of ten runs
    ("compare [s]", 5.8, 4.0, "lower"),  # README of 4a8b2fe: 5.6-6.0 s
    ("study [runs/min]", 260.0, 400.0, "higher"),  # the issue: 378 runs in 87 s
    ("cold [s]", 45.0, 20.0, "lower"),  # the issue: 40-50 s
)
PAPER_RUN = """
import json, time
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario
scenario = build_scenario(load_config("configs/paper_tables.toml", {overrides}))
start = time.perf_counter()
run_closed_loop(scenario, "proposed")
warm_up = time.perf_counter() - start
walls = [run_closed_loop(scenario, "proposed").wall_time for _ in range({repeats})]
duration = scenario.config["simulation"]["duration"]
print(json.dumps({{"warm_up": warm_up, "rtf": duration / min(walls)}}))
"""
COLD_RUN = """
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario
run_closed_loop(build_scenario(load_config("configs/paper_tables.toml", {
    "simulation.duration": 0.01, "metrics.healthy_window": [0.0, 0.005],
    "metrics.faulty_window": [0.005, 0.01]})), "proposed")
"""


def _run(build: Path, caches: Path, arguments: list[str]) -> tuple[float, str]:
    """Wall time [s] and stdout of `python ARGUMENTS` in `build`, with its caches."""
    env = {**os.environ, "PYTHONPATH": str(build), "NUMBA_CACHE_DIR": str(caches / "numba"),
           "HYDFTC_CACHE_DIR": str(caches / "hydftc")}
    start = time.perf_counter()
    done = subprocess.run([sys.executable, *arguments], cwd=build, env=env, check=True,
                          capture_output=True, text=True)
    return time.perf_counter() - start, done.stdout


def paper_rtf(build: Path, caches: Path, repeats: int) -> float:
    """Real-time factor of the paper's 100 s run, best of `repeats` warm runs."""
    _, out = _run(build, caches, ["-c", PAPER_RUN.format(overrides="{}", repeats=repeats)])
    return json.loads(out.strip().splitlines()[-1])["rtf"]


def compare_wall(build: Path, caches: Path, repeats: int) -> float:
    """Wall time [s] of `hydftc compare configs/paper_tables.toml`, warm, best of `repeats`."""
    command = ["-m", "hydftc.cli", "compare", "configs/paper_tables.toml"]
    _run(build, caches, command)  # warm-up
    return min(_run(build, caches, command)[0] for _ in range(repeats))


def study_rate(build: Path, caches: Path) -> float:
    """Runs per minute of the example study, warm (the compare above compiled its loop)."""
    with tempfile.TemporaryDirectory() as out:
        dry = _run(build, caches, ["-m", "hydftc.cli", "sweep", "configs/sweep_leakage.toml",
                                   "--dry-run"])[1]
        runs = len(dry.strip().splitlines()) - 1
        wall, _ = _run(build, caches, ["-m", "hydftc.cli", "sweep", "configs/sweep_leakage.toml",
                                       "--out", f"{out}/study"])
    return runs / wall * 60.0


def cold_start(build: Path) -> float:
    """Wall time [s] of a 0.01 s run on empty caches, imports included."""
    with tempfile.TemporaryDirectory() as empty:
        return _run(build, Path(empty), ["-c", COLD_RUN])[0]


def _export(revision: str, into: Path) -> Path:
    """The baseline's files (`git archive`), nothing of this checkout touched."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", revision], check=True,
                             capture_output=True).stdout
    into.mkdir(parents=True)
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into


def main(revision: str, repeats: int) -> None:
    """Measure both builds, alternating, and print the figures against the targets."""
    with tempfile.TemporaryDirectory(prefix="hydftc_baseline_") as tmp:
        builds = {"baseline": _export(revision, Path(tmp) / "build"), "this build": REPO}
        caches = {name: Path(tmp) / f"caches_{i}" for i, name in enumerate(builds)}
        figures: dict[str, dict[str, float]] = {name: {} for name in builds}
        for name, build in builds.items():
            figures[name]["cold [s]"] = cold_start(build)
        for name, build in builds.items():
            figures[name]["compare [s]"] = compare_wall(build, caches[name], repeats)
        for name, build in builds.items():
            figures[name]["paper run RTF"] = paper_rtf(build, caches[name], repeats)
        for name, build in builds.items():
            figures[name]["study [runs/min]"] = study_rate(build, caches[name])
    print(f"baseline {revision} and this build, measured side by side "
          f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores)")
    print(f"{'measure':<18} {'baseline':>9} {'this':>9} {'ratio':>7} | {'issue: baseline':>15} "
          f"{'target':>7} {'ratio':>7} {'met':>4}")
    for measure, quoted, target, better in TARGETS:
        old, new = figures["baseline"][measure], figures["this build"][measure]
        needed = target / quoted
        met = new / old >= needed if better == "higher" else new / old <= needed
        print(f"{measure:<18} {old:>9.2f} {new:>9.2f} {new / old:>7.2f} | {quoted:>15.1f} "
              f"{target:>7.1f} {needed:>7.2f} {'yes' if met else 'no':>4}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default=BASELINE, help=f"git revision ({BASELINE})")
    parser.add_argument("--repeats", type=int, default=3, help="best of N (3)")
    args = parser.parse_args()
    main(args.baseline, args.repeats)
