"""`diagnose_accommodate` against `bc2` on the fault catalogue's knee faults and under mismatch.

Run from the repository root (one short run per case and controller, one at a time)::

    python experiments/accommodation_evaluation.py --out /tmp/accommodation.json > /tmp/acc.md
    python experiments/accommodation_evaluation.py --joint hip --no-mismatch > /tmp/acc_hip.md

Each case is one entry of the ``faults[0]`` axis of configs/fault_catalogue.toml on the knee, in
the scenario of configs/paper_tables.toml, shortened: the fault at ONSET, the run DURATION long,
the healthy window [0.5, ONSET], the transient window [ONSET, FAULTY_START) and the faulty window
[FAULTY_START, DURATION]; the stated sensor noise (1e-4 rad, 2e4 Pa) and the paper's matched
disturbances off (the diagnoser's model does not know them), as in
experiments/diagnosis_evaluation.py. The loop's diagnoser is ``residual_bank``: an observer
with the same parameters and inputs as the law's own bank, so its recorded alarm is the one the
law acted on. Healthy runs under the stated model mismatch (valve gain 0.85/1.15, bulk modulus
0.7/1.3, link masses 0.75/1.25) give the robustness rows. Targets (issue 22, item 4): do no harm
(RMSE <= 1.05 x bc2 on every joint, transient peak <= 1.1 x bc2), help (RMSE <= 0.5 x bc2 on
the faulty joint for plant faults and pressure-sensor bias and gain), healthy within 5 % of bc2.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from hydftc.analysis.diagnosis import fault_truth
from hydftc.core.errors import SimulationError
from hydftc.diagnosers.alarms import decode_alarms
from hydftc.model import load_robot
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "configs" / "fault_catalogue.toml"
SCENARIO = ROOT / "configs" / "paper_tables.toml"
ONSET, FAULTY_START, DURATION = 2.0, 6.0, 8.0  # [s]
POSITION_NOISE, PRESSURE_NOISE = 1.0e-4, 2.0e4  # [rad], [Pa] (std)
CONTROLLERS = ("bc2", "diagnose_accommodate")
HELP_TYPES = {"internal_leakage", "external_leakage", "supply_pressure_drop", "valve_gain_loss",
              "valve_bias"}
HELP_SENSOR_MODES = {"bias", "gain"}  # pressure sensor
MISMATCH = [("mismatch.valve_gain_scale", 0.85), ("mismatch.valve_gain_scale", 1.15),
            ("mismatch.bulk_modulus_scale", 0.7), ("mismatch.bulk_modulus_scale", 1.3),
            ("mismatch.mass_scale", 0.75), ("mismatch.mass_scale", 1.25)]


MOVES = {"knee_cylinder": "hip_cylinder", "knee_fe": "hip_fe"}  # --joint hip


def cases(joint: str = "knee") -> list[dict[str, Any]]:
    """The catalogue's knee faults (nonzero sizes), moved to ONSET (and to the hip: no supply)."""
    axis = tomllib.loads(STUDY.read_text())["axis"][0]["values"]
    faults = [dict(f, onset=ONSET) for f in axis if f.get("magnitude", 1.0) != 0.0]
    if joint == "knee":
        return faults
    return [{k: MOVES.get(v, v) if isinstance(v, str) else v for k, v in f.items()}
            for f in faults if f["type"] != "supply_pressure_drop"]


def run(robot, controller: str, fault: dict[str, Any] | None,
        extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """RMSE per joint in the healthy and faulty windows, transient peak [deg], alarms."""
    overrides: dict[str, Any] = {
        "simulation.duration": DURATION, "faults": [fault] if fault else [],
        "noise.position_std": POSITION_NOISE, "noise.pressure_std": PRESSURE_NOISE,
        "disturbances.matched.amplitudes": [0.0, 0.0], "diagnosis.diagnoser": "residual_bank",
        "controller.detection_ignore_until": 0.5, "simulation.on_limit": "continue",
        "simulation.cavitation": True,  # as the catalogue (A150-A153, A158)
        "metrics.healthy_window": [0.5, ONSET], "metrics.faulty_window": [FAULTY_START, DURATION],
        "metrics.transient_window": FAULTY_START - ONSET,
        **(extra or {}),
    }
    config = load_config(SCENARIO, overrides)
    try:
        result = run_closed_loop(build_scenario(config, robot), controller)
    except SimulationError as err:
        return {"failed": str(err)}
    trace = result.trace
    t, e = trace.error_time, np.degrees(trace.error)  # (N,), (N, n)

    def rms(lo: float, hi: float) -> list[float]:
        m = (t >= lo) & (t < hi)
        return [float(x) for x in np.sqrt(np.mean(e[m] ** 2, axis=0))]

    m = (t >= ONSET) & (t < FAULTY_START)
    alarms = decode_alarms(robot, trace.alarm)
    return {"healthy": rms(0.5, ONSET), "faulty": rms(FAULTY_START, DURATION + 1.0),
            "peak": [float(x) for x in np.abs(e[m]).max(axis=0)],
            "alarms": [f"{a.time:.2f} s {a.fault_type} {a.mode} {a.location} "
                       f"{a.magnitude:.3g}".replace("  ", " ") for a in alarms]}


def label(fault: dict[str, Any] | None) -> str:
    """A case's short name."""
    if not fault:
        return "healthy"
    truth = fault_truth(fault)
    mode = f" {truth.mode}" if truth.mode else ""
    size = f" {fault['magnitude']:g}" if "magnitude" in fault else ""
    return f"{truth.fault_type}{mode}{size}"


def verdicts(fault: dict[str, Any] | None, ours: dict[str, Any], base: dict[str, Any]) \
        -> dict[str, Any]:
    """Ratios against bc2 and which targets are met (help: on the faulty joint)."""
    if "failed" in ours or "failed" in base:  # no harm: no stop, or bc2's own stop exactly
        return {"no_harm": "failed" not in ours or _stop(ours) == _stop(base), "help": None}
    window = "faulty" if fault else "healthy"
    rmse = [a / b for a, b in zip(ours[window], base[window], strict=True)]
    peak = [a / b for a, b in zip(ours["peak"], base["peak"], strict=True)]
    out: dict[str, Any] = {"rmse_ratio": rmse, "peak_ratio": peak}
    if not fault:
        out["no_harm"] = max(rmse) <= 1.05
        out["help"] = None
        return out
    out["no_harm"] = max(rmse) <= 1.05 and max(peak) <= 1.1
    truth = fault_truth(fault)
    wanted = truth.fault_type in HELP_TYPES or (
        truth.fault_type == "pressure_sensor" and truth.mode in HELP_SENSOR_MODES)
    joint = 0 if str(fault.get("actuator", "")).startswith("hip") else 1
    out["help"] = (max(rmse) <= 0.5 if truth.fault_type == "supply_pressure_drop"
                   else rmse[joint] <= 0.5) if wanted else None
    return out


def main() -> int:
    """Run the cases one at a time; print the markdown table; optionally the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="JSON of every run")
    parser.add_argument("--limit", type=int, default=0, help="first N fault cases only")
    parser.add_argument("--no-mismatch", action="store_true", help="skip the mismatch runs")
    parser.add_argument("--joint", choices=("knee", "hip"), default="knee",
                        help="the faults on the knee (the catalogue's) or moved to the hip")
    parser.add_argument("--paper", action="store_true",
                        help="the paper's scenario as it is (configs/paper_tables.toml), "
                             "bc2, composite and diagnose_accommodate")
    parser.add_argument("--table", type=Path, help="print the table of this JSON (no runs)")
    args = parser.parse_args()
    if args.table:
        rows = json.loads(args.table.read_text())
        for r in rows:
            r.update(verdicts(r["fault"], r[CONTROLLERS[1]], r[CONTROLLERS[0]]))
        print(markdown(rows))
        return 0
    robot = load_robot(ROOT / "robots" / "hyq_leg.urdf")
    if args.paper:
        print(paper(robot))
        return 0
    todo: list[tuple[str, dict[str, Any] | None, dict[str, Any]]] = [("healthy", None, {})]
    todo += [(label(f), f, {}) for f in cases(args.joint)[: args.limit or None]]
    if not args.no_mismatch:
        todo += [(f"healthy, {k.split('.')[1]} {v:g}", None, {k: v}) for k, v in MISMATCH]
    rows = []
    for name, fault, extra in todo:
        runs = {c: run(robot, c, fault, extra) for c in CONTROLLERS}
        row = {"case": name, "fault": fault, "extra": extra, **runs,
               **verdicts(fault, runs[CONTROLLERS[1]], runs[CONTROLLERS[0]])}
        rows.append(row)
        print(f"{name}: {row.get('rmse_ratio')} no_harm={row['no_harm']} help={row['help']}",
              file=sys.stderr, flush=True)
        if args.out:
            args.out.write_text(json.dumps(rows, indent=1, default=_plain))
    print(markdown(rows))
    return 0


def paper(robot) -> str:
    """RMSE per joint (hip / knee) [deg] in the paper run's windows, and the first alarms."""
    config = load_config(SCENARIO, {"diagnosis.diagnoser": "residual_bank"})
    lines = ["| controller | healthy-window RMSE [deg] | faulty-window RMSE [deg] | "
             "the loop's residual_bank alarms (first four) |", "|---|---|---|---|"]
    for name in ("bc2", "composite", CONTROLLERS[1]):
        trace = run_closed_loop(build_scenario(config, robot), name).trace
        t, e = trace.error_time, np.degrees(trace.error)
        rms = []
        for key in ("healthy_window", "faulty_window"):
            lo, hi = config["metrics"][key]
            m = (t >= lo) & (t < hi)
            rms.append([float(x) for x in np.sqrt(np.mean(e[m] ** 2, axis=0))])
        alarms = [f"{a.time:.1f} s {a.fault_type} {a.location}".strip()
                  for a in decode_alarms(robot, trace.alarm)[:4]]
        lines.append(f"| {name} | {_f(rms[0])} | {_f(rms[1])} | {'; '.join(alarms)} |")
    return "\n".join(lines)


def _plain(x: Any) -> Any:
    return None if isinstance(x, float) and not math.isfinite(x) else str(x)


def _stop(run: dict[str, Any]) -> str:
    """'stopped at t = ... s' of a failed run, else '-'."""
    found = re.search(r"at t = ([0-9.]+) s", run.get("failed", ""))
    return f"stopped at {float(found.group(1)):g} s" if found else "-"


def _f(values: list[float] | None) -> str:
    return "-" if not values else " / ".join(f"{v:.3g}" for v in values)


def markdown(rows: list[dict[str, Any]]) -> str:
    """The table of docs/diagnosis.md (joints hip / knee, degrees).

    "floor": the faulty-window RMSE over bc2's on the fault-free run in the same window, on the
    worst joint: where bc2 is already within twice that floor, halving its RMSE is below what
    the law reaches without any fault.
    """
    floor = next((r[CONTROLLERS[0]]["faulty"] for r in rows if r["case"] == "healthy"), None)
    lines = ["| case | bc2 RMSE [deg] | d_a RMSE [deg] | RMSE ratio | peak ratio | "
             "d_a / fault-free floor | do no harm | help | the law's alarms (first two) |",
             "|---|---|---|---|---|---|---|---|---|"]
    harm = helped = wanted = floored = 0
    for r in rows:
        ours, base = r[CONTROLLERS[1]], r[CONTROLLERS[0]]
        window = "faulty" if r["fault"] else "healthy"
        harm += bool(r["no_harm"])
        if "failed" in ours or "failed" in base:
            lines.append(f"| {r['case']} | {_stop(base)} | {_stop(ours)} | | | | "
                         f"{'yes' if r['no_harm'] else 'no'} | | |")
            continue
        to_floor = max(a / b for a, b in zip(ours["faulty"], floor, strict=True)) \
            if floor else math.nan
        if r["help"] is not None:
            wanted += 1
            helped += bool(r["help"])
            floored += bool(r["help"]) or to_floor <= 1.1
        help_text = "-" if r["help"] is None else ("yes" if r["help"] else "no")
        lines.append(f"| {r['case']} | {_f(base[window])} | {_f(ours[window])} | "
                     f"{_f(r['rmse_ratio'])} | {_f(r['peak_ratio']) if r['fault'] else '-'} | "
                     f"{to_floor:.2f} | {'yes' if r['no_harm'] else 'no'} | {help_text} | "
                     f"{'; '.join(ours['alarms'][:2]) or '-'} |")
    lines += ["", f"Do no harm: {harm} / {len(rows)} cases; help (RMSE <= 0.5 x bc2): "
              f"{helped} / {wanted}; help or within 1.1 x the fault-free floor: "
              f"{floored} / {wanted}."]
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
