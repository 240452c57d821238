"""Evaluate the isolating diagnoser (`residual_bank`) on the fault catalogue's faults.

Run from the repository root (about 50 short runs; 10-20 minutes on a shared 2-core machine)::

    python experiments/diagnosis_evaluation.py --out /tmp/diagnosis.json > /tmp/diagnosis.md

Each case is one entry of the ``faults[0]`` axis of configs/fault_catalogue.toml (every built-in
type at the catalogue's two sizes and profiles), on the knee as there and moved to the hip
(the shared supply's drop once), against the catalogue's controller ``proposed`` in the
scenario of configs/paper_tables.toml, shortened: the fault at ONSET, the run DURATION long
(the catalogue's 5 s transient window after the onset), recorded at every controller sample,
with the stated sensor noise (1e-4 rad, 2e4 Pa). The paper's matched disturbances are off in
the cases (the diagnoser's model does not know them; the healthy runs show them once, on). The
known load is the scenario's end-effector force. A run that reaches a stroke end continues on
the end stop (the catalogue's study stops there). Healthy runs (three seeds) at the stated noise
and three times it give the false alarms. The paper's detector (`leakage_only`) is scored on
the same runs.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import tomllib
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from hydftc.analysis.diagnosis import Score, fault_truth, measurements_of, score
from hydftc.core.errors import SimulationError
from hydftc.diagnosers import registry
from hydftc.model import load_robot
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "configs" / "fault_catalogue.toml"
SCENARIO = ROOT / "configs" / "paper_tables.toml"
ONSET = 2.0  # [s]
DURATION = 7.0  # [s]
POSITION_NOISE, PRESSURE_NOISE = 1.0e-4, 2.0e4  # [rad], [Pa] (std)
HEALTHY_SEEDS = (1, 2, 3)
MOVES = {"knee_cylinder": "hip_cylinder", "knee_fe": "hip_fe"}


def cases() -> list[tuple[str, dict[str, Any] | None]]:
    """(joint, fault entry or None) of every case: the catalogue's faults on knee and hip."""
    axis = tomllib.loads(STUDY.read_text())["axis"][0]["values"]
    faults = [dict(f, onset=ONSET) for f in axis if f.get("magnitude", 1.0) != 0.0]
    out: list[tuple[str, dict[str, Any] | None]] = [("knee", f) for f in faults]
    for f in faults:
        if f["type"] == "supply_pressure_drop":
            continue
        out.append(("hip", {k: MOVES.get(v, v) if isinstance(v, str) else v
                            for k, v in f.items()}))
    return out


def run_case(robot, fault: dict[str, Any] | None, noise: float = 1.0, seed: int = 0,
             matched: bool = False) -> tuple[dict[str, Score], float, tuple]:
    """Scores of both diagnosers on one run, the diagnosis wall time [s], the bank's alarms."""
    overrides: dict[str, Any] = {
        "simulation.duration": DURATION, "simulation.record_period": 2.0e-4,
        "faults": [fault] if fault else [], "noise.position_std": noise * POSITION_NOISE,
        "noise.pressure_std": noise * PRESSURE_NOISE, "noise.seed": seed,
        "metrics.healthy_window": [0.5, ONSET], "metrics.faulty_window": [ONSET, DURATION],
        "controller.detection_ignore_until": 0.5, "simulation.on_limit": "continue",
    }
    if not matched:
        overrides["disturbances.matched.amplitudes"] = [0.0, 0.0]
    config = load_config(SCENARIO, overrides)
    result = run_closed_loop(build_scenario(config, robot), "proposed")
    meas = measurements_of(result.trace)
    dist = config["disturbances"]
    truth = fault_truth(fault)
    started = time.perf_counter()
    bank = registry.make("residual_bank", robot, load_force=list(dist["external_force"]),
                         load_rate=float(dist["external_force_rate"]))
    alarms = bank.diagnose(meas)
    scores = {"residual_bank": score(alarms, truth, result.trace, bank.params["window"])}
    wall = time.perf_counter() - started
    scores["leakage_only"] = score(registry.make("leakage_only", robot).diagnose(meas), truth,
                                   result.trace)
    return scores, wall, alarms


def _label(fault: dict[str, Any] | None) -> str:
    if not fault:
        return "healthy"
    t = fault_truth(fault)
    mode = f" {t.mode}" if t.mode else ""
    size = f" {fault['magnitude']:g}" if "magnitude" in fault else ""
    return f"{t.fault_type}{mode}{size} @ {t.location}"


def main() -> int:
    """Run the cases; print the markdown tables; optionally write the JSON of every score."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="JSON of every score")
    parser.add_argument("--limit", type=int, default=0, help="first N cases only (a check)")
    args = parser.parse_args()
    robot = load_robot(ROOT / "robots" / "hyq_leg.urdf")
    rows: list[dict[str, Any]] = []
    todo = cases()[: args.limit or None]
    for joint, fault in todo:
        try:
            scores, wall, _ = run_case(robot, fault)
        except SimulationError as err:  # the closed loop itself fails (as in the catalogue)
            rows.append({"joint": joint, "case": _label(fault), "fault": fault,
                         "failed": str(err)})
            print(f"{joint} {_label(fault)}: run failed ({err})", file=sys.stderr)
            continue
        rows.append({"joint": joint, "case": _label(fault), "fault": fault, "wall": wall,
                     **{k: s._asdict() | {"truth": s.truth._asdict()} for k, s in
                        scores.items()}})
        print(f"{joint} {_label(fault)}: {scores['residual_bank'].diagnosed}", file=sys.stderr)
    healthy = []
    for noise in (1.0, 3.0):
        for seed in HEALTHY_SEEDS:
            scores, _, alarms = run_case(robot, None, noise, seed)
            healthy.append({"noise": noise, "seed": seed, "matched": False, "alarms": [
                f"{a.time:.1f} s {a.fault_type} {a.location} {a.mode}".strip()
                for a in alarms], **{k: s.false_alarms for k, s in scores.items()}})
    scores, _, alarms = run_case(robot, None, 1.0, HEALTHY_SEEDS[0], matched=True)
    healthy.append({"noise": 1.0, "seed": HEALTHY_SEEDS[0], "matched": True, "alarms": [
        f"{a.time:.1f} s {a.fault_type} {a.location} {a.mode}".strip() for a in alarms],
        **{k: s.false_alarms for k, s in scores.items()}})
    if args.out:
        args.out.write_text(json.dumps({"cases": rows, "healthy": healthy}, indent=1,
                                       default=lambda x: None if isinstance(x, float)
                                       and not math.isfinite(x) else x))
    print(markdown(rows, healthy))
    return 0


def _fmt(x: Any, digits: str = ".2f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else \
        format(x, digits)


def markdown(rows: list[dict[str, Any]], healthy: list[dict[str, Any]]) -> str:
    """The evaluation's tables (confusion, delays, magnitudes, false alarms)."""
    lines = ["| joint | fault (size) | residual_bank: first isolating alarm | correct | "
             "detection delay [s] | isolation delay [s] | estimate | true value (window mean) "
             "| last alarm | leakage_only |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "failed" in r:
            lines.append(f"| {r['joint']} | {r['case']} | closed loop failed: "
                         f"{r['failed'].split(': ', 1)[-1][:60]} | | | | | | | |")
            continue
        b, lo = r["residual_bank"], r["leakage_only"]
        lines.append(f"| {r['joint']} | {r['case']} | {b['diagnosed']} | "
                     f"{'yes' if b['correct'] else 'no'} | {_fmt(b['detection_delay'])} | "
                     f"{_fmt(b['isolation_delay'])} | {_fmt(b['magnitude'], '.3g')} | "
                     f"{_fmt(b['true_magnitude'], '.3g')} | {b['final']} | "
                     f"{lo['diagnosed']} |")
    by_type: Counter[str] = Counter()
    right: Counter[str] = Counter()
    scored = [r for r in rows if "failed" not in r]
    for r in scored:
        key = r["residual_bank"]["truth"]["fault_type"]
        by_type[key] += 1
        right[key] += bool(r["residual_bank"]["correct"])
    lines += ["", "| fault type | runs | isolated correctly (residual_bank) | "
              "leakage_only correct |", "|---|---|---|---|"]
    for key in by_type:
        lo_right = sum(bool(r["leakage_only"]["correct"]) for r in scored
                       if r["leakage_only"]["truth"]["fault_type"] == key)
        lines.append(f"| {key} | {by_type[key]} | {right[key]} | {lo_right} |")
    lines += ["", "| noise (x stated) | matched disturbances | seed | residual_bank alarms | "
              "which | leakage_only alarms |", "|---|---|---|---|---|---|"]
    for h in healthy:
        lines.append(f"| {h['noise']:g} | {'on' if h['matched'] else 'off'} | {h['seed']} | "
                     f"{h['residual_bank']} | {'; '.join(h['alarms']) or '-'} | "
                     f"{h['leakage_only']} |")
    walls = [r["wall"] for r in scored]
    if walls:
        lines += ["", f"Diagnosis wall time per {DURATION:g} s run: median "
                  f"{np.median(walls):.1f} s."]
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
