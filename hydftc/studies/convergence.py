"""`hydftc convergence`: how accurate the plant integration is, against a converged solution.

For one scenario (the paper's table scenario) and the paper's three controllers:

- the *converged solution*: RK4 at `CONVERGED_STEP` (10 us, 20 times below the controller
  period, 2.5 times below the finest candidate: its truncation error is (10/25)^4 = 2.6 % of
  the 25 us run's, A51);
- the *round-off ensemble*: the converged solution with one input changed by 1e-15 relative
  (`ENSEMBLE`, the external force's x-component, as in A21): the spread that round-off alone
  produces, the yardstick;
- the *candidates*: RK4 at every step from 25 us to the controller period that divides it, and
  the BS3 pair at several tolerances (`hydftc.plant.integrator`).

For every run: the Tables 3-6 cells against the converged solution's (largest relative
deviation), the detection times (largest difference), the trajectory's max |q - q_conv| (q_conv:
the converged run's position) over growing horizons (`HORIZONS`; over the first
`ORDER_HORIZON`, before the closed loop's round-off amplification sets in, the integration order
shows), the plant's derivative evaluations (the cost) and the wall time. The recommendation: the
cheapest candidate whose cells stay inside the ensemble's spread and whose detection times stay
within one controller period of the converged solution's. The stiffest mode of the pressure
dynamics and RK4's stability limit come from `hydftc.studies.stiffness` along the converged run.
Runs are recorded at every controller sample (detection times at the
sample's resolution).
"""

from __future__ import annotations

import datetime
import math
import os
from collections.abc import Mapping, Sequence
from concurrent.futures import as_completed
from typing import Any, NamedTuple

import numpy as np

from hydftc import __version__
from hydftc.analysis.metrics import RunMetrics
from hydftc.analysis.report import cells, markdown_table
from hydftc.compiler import progress as progress_
from hydftc.controllers.names import PAPER_CONTROLLERS, PROPOSED
from hydftc.core.deprecation import renamed_attributes
from hydftc.core.errors import SimulationError
from hydftc.core.workers import worker_pool
from hydftc.results.run_result import compile_once, simulate
from hydftc.simulation import build_scenario
from hydftc.simulation.config import load_config
from hydftc.studies.stiffness import (
    actuator_estimates,
    perturbation_growth,
    stable_step,
    stiffest_mode,
)

CONTROLLERS = PAPER_CONTROLLERS
#: RK4 step of the converged solution [s] (A51).
CONVERGED_STEP = 1e-5
#: RK4 candidate steps [s]: every divisor of the 0.2 ms controller period from 25 us.
RK4_STEPS = (2.5e-5, 4e-5, 5e-5, 2e-4 / 3, 1e-4, 2e-4)
#: BS3 candidate tolerances, rtol = atol [-] (at 1e-4 and above one step per sample passes).
BS3_TOLERANCES = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
#: Relative changes of the perturbed input of the round-off ensemble [-] (8 members).
ENSEMBLE = (-4e-15, -3e-15, -2e-15, -1e-15, 1e-15, 2e-15, 3e-15, 4e-15)
#: The perturbed input: a component of a list-valued config field (A21's).
PERTURBED = ("disturbances.external_force", 0)
#: Relative slack on one controller period when detection times are compared [-]: their
#: difference carries the round-off of subtracting two sample instants (about 1e-11 relative).
SAMPLE_ROUNDING = 1e-6
#: Horizons of the trajectory error max |q - q_conv| over [0, horizon] [s]: round-off
#: amplification by the closed loop reaches the integration error within the first second
#: (smoke run: 1e-2 deg at 1 s), so the order shows only over the first milliseconds.
HORIZONS = (0.01, 0.03, 0.1, 0.3, 1.0, 10.0, 100.0)
#: The horizon the observed order is read from [s].
ORDER_HORIZON = 0.01
#: Record rows kept per run for the trajectory comparison: every STRIDE-th (1 ms at 0.2 ms).
STRIDE = 5
#: States of the converged run screened by the hydraulic estimates: every ...-th kept row [-].
SCREEN_STRIDE = 10
#: States with the largest estimate that get the full eigen-analysis [-].
STIFF_STATES = 12
#: Steps of the stability measurement, as multiples of the predicted RK4 limit [-].
GROWTH_FACTORS = (0.5, 0.9, 0.97, 1.03, 1.1, 1.5)


class Variant(NamedTuple):
    """One integration setting of the study.

    Attributes:
        label: Short name, e.g. "rk4 25us", "bs3 1e-05", "converged", "ensemble +1e-15".
        kind: "converged", "ensemble", "rk4" or "bs3".
        overrides: Config overrides of the variant (besides the study's own).
    """

    label: str
    kind: str
    overrides: dict


class RunSummary(NamedTuple):
    """What a worker sends back of one run (the trace stays in the worker).

    Attributes:
        label: The variant's label.
        controller: Controller name.
        metrics: The run's metrics.
        detection: Detection time per actuator [s] (None: none).
        position: Joint positions at every STRIDE-th record row (R, n) [rad].
        states: For the converged solution only: (time (R,), x (R, 4n), u (R, n)) at the same rows.
        plant_steps: (accepted, rejected) plant steps [-].
        derivatives: Plant derivative evaluations of the run [-].
        wall_time: Simulation wall time [s] (on a loaded machine: indicative only).
    """

    label: str
    controller: str
    metrics: RunMetrics
    detection: tuple[float | None, ...]
    position: np.ndarray
    states: tuple | None
    plant_steps: tuple[int, int]
    derivatives: int
    wall_time: float


def variants(config: Mapping[str, Any]) -> list[Variant]:
    """The study's variants: converged solution, ensemble, RK4 steps, BS3 tolerances."""
    key, index = PERTURBED
    section, field = key.split(".")
    base = list(config[section][field])
    found = [Variant("converged", "converged", {})]
    for change in ENSEMBLE:
        value = base.copy()
        value[index] = base[index] * (1.0 + change)
        found.append(Variant(f"ensemble {change:+.0e}", "ensemble", {key: value}))
    found += [Variant(f"rk4 {h * 1e6:.3g}us", "rk4", {"simulation.plant_step": h})
              for h in RK4_STEPS]
    for variant in found:  # explicit, whatever the schema's default
        variant.overrides.setdefault("simulation.integrator", "rk4")
    found += [Variant(f"bs3 {tol:.0e}", "bs3", {"simulation.integrator": "bs3",
                                                 "simulation.rtol": tol, "simulation.atol": tol})
              for tol in BS3_TOLERANCES]
    return found


def variant_config(path: str, variant: Variant) -> dict:
    """The variant's resolved config: every sample recorded, `CONVERGED_STEP` unless set."""
    period = load_config(path)["simulation"]["controller_period"]
    return load_config(path, {"simulation.record_period": period,
                              "simulation.plant_step": CONVERGED_STEP, **variant.overrides})


def derivative_count(config: Mapping[str, Any], samples: int, steps: tuple[int, int]) -> int:
    """Plant derivative evaluations of a run [-]: RK4 4 per step; BS3 1 per sample + 3 per try."""
    if config["simulation"]["integrator"] == "rk4":
        return 4 * steps[0]
    return samples + 3 * (steps[0] + steps[1])


def run_variant(path: str, variant: Variant, controller: str) -> RunSummary:
    """Simulate one variant with one controller (in a worker) and summarise it."""
    config = variant_config(path, variant)
    result = simulate(build_scenario(config), controller)
    trace = result.trace
    rows = slice(None, None, STRIDE)
    states = None
    if variant.kind == "converged":
        x = np.hstack([trace.position[rows], trace.velocity[rows], trace.pressure_cap[rows],
                       trace.pressure_rod[rows]])
        states = (trace.time[rows].copy(), x, trace.command[rows].copy())
    metrics = result.metrics
    detection = tuple(d.detection_time for d in metrics.faults.detection)
    samples = len(trace.error_time)
    steps = result.plant_steps
    if steps is None:  # a simulated run always counts them; only loaded runs have none
        raise SimulationError(f"{variant.label} ({controller}): the run counted no plant steps")
    return RunSummary(variant.label, controller, metrics, detection,
                      trace.position[rows].copy(), states, steps,
                      derivative_count(config, samples, steps), result.wall_time)


def run_study(path: str, jobs: int | None = None,
              progress: bool | None = None) -> dict[tuple[str, str], RunSummary]:
    """Every (variant, controller) run, on `jobs` worker processes: {(label, controller): run}."""
    tasks = [(v, c) for v in variants(load_config(path)) for c in CONTROLLERS]
    jobs = jobs or min(len(tasks), os.cpu_count() or 1)
    compile_once([build_scenario(load_config(path))], CONTROLLERS, enabled=progress)
    done: dict[tuple[str, str], RunSummary] = {}
    with (progress_.bar(len(tasks), f"convergence study ({jobs} processes)", progress) as shown,
          worker_pool(jobs) as pool):
        futures = [pool.submit(run_variant, path, v, c) for v, c in tasks]
        for future in as_completed(futures):
            run = future.result()
            done[(run.label, run.controller)] = run
            shown.update(1)
    return done


# --------------------------------------------------------------------------- analysis
def _finite(difference: float | None) -> float:
    """A detection-time difference, inf where one run detected and the other did not [s]."""
    return math.inf if difference is None else difference


def _cell_deviation(run: Mapping[str, RunMetrics], converged: Mapping[str, RunMetrics]) -> dict:
    """Largest |ours / converged - 1| over the table cells, and where."""
    def converged_value(metric: str, name: str, window: str, joint: int) -> float:
        return converged[name].value(metric, window, joint)

    compared = cells(run, converged_value)
    worst = max(compared, key=lambda c: abs(c.ratio - 1.0))
    return {"max_relative": abs(worst.ratio - 1.0), "cells": len(compared),
            "where": f"{worst.controller} {worst.window} {worst.metric} joint {worst.joint + 1}",
            "value": worst.ours, "converged": worst.reference}


def within_one_period(difference: float | None, period: float) -> bool:
    """Whether two runs' detection times differ by at most one controller period [s].

    Detection times are sample instants k T, so their difference is a whole number of periods
    up to the subtraction's round-off (300002 T - 300001 T is 2.00000000007e-4 s at T = 0.2 ms):
    it is compared with the period widened by SAMPLE_ROUNDING. None (a detection missing in one
    run) is not within.
    """
    return difference is not None and difference <= period * (1.0 + SAMPLE_ROUNDING)


def _detection_difference(runs: Sequence[RunSummary],
                          converged: Sequence[RunSummary]) -> float | None:
    """Largest |t_detect - t_detect_conv| [s] over controllers and actuators (None: one missing)."""
    worst = 0.0
    for run, conv in zip(runs, converged, strict=True):
        for ours, theirs in zip(run.detection, conv.detection, strict=True):
            if (ours is None) != (theirs is None):
                return None
            if ours is not None and theirs is not None:
                worst = max(worst, abs(ours - theirs))
    return worst


def _trajectory_errors(runs: Sequence[RunSummary], converged: Sequence[RunSummary],
                       period: float) -> dict[str, float]:
    """Max |q - q_conv| over [0, horizon] per horizon (key: "%g" s) [rad], controllers and joints.

    A horizon beyond the run is the whole run.
    """
    out = {}
    for horizon in HORIZONS:
        rows = int(round(horizon / (period * STRIDE))) + 1
        out[f"{horizon:g}"] = max(float(np.max(np.abs(r.position[:rows] - f.position[:rows])))
                                  for r, f in zip(runs, converged, strict=True))
    return out


def compare_variant(runs: Sequence[RunSummary], converged: Sequence[RunSummary],
                    period: float) -> dict:
    """One variant's figures against the converged solution (both in CONTROLLERS order)."""
    trajectory = _trajectory_errors(runs, converged, period)
    return {
        "cells": _cell_deviation({r.controller: r.metrics for r in runs},
                                 {r.controller: r.metrics for r in converged}),
        "detection_difference": _detection_difference(runs, converged),
        "detection_times": {r.controller: list(r.detection) for r in runs},
        "trajectory": trajectory,
        "trajectory_max": trajectory[f"{HORIZONS[-1]:g}"],
        "trajectory_early_max": trajectory[f"{ORDER_HORIZON:g}"],
        "derivatives": sum(r.derivatives for r in runs),
        "plant_steps": {r.controller: list(r.plant_steps) for r in runs},
        "wall_time": sum(r.wall_time for r in runs),
    }


def observed_orders(errors: Sequence[float], sizes: Sequence[float]) -> list[float | None]:
    """log(e_k / e_k+1) / log(s_k / s_k+1) of successive (error, step or tolerance) pairs."""
    out: list[float | None] = []
    for k in range(len(errors) - 1):
        ok = errors[k] > 0.0 and errors[k + 1] > 0.0
        out.append(math.log(errors[k] / errors[k + 1]) / math.log(sizes[k] / sizes[k + 1])
                   if ok else None)
    return out


def stability(path: str, converged: RunSummary) -> dict:
    """The stiffest mode along the converged run and RK4's stability limit there.

    Screens every SCREEN_STRIDE-th kept state by the hydraulic estimates, takes the full
    eigen-analysis at the STIFF_STATES largest, and measures the perturbation growth under
    RK4 steps of GROWTH_FACTORS times the predicted limit at the stiffest.
    """
    scenario = build_scenario(load_config(path))
    robot, plant = scenario.robot, scenario.plant
    if converged.states is None:
        raise SimulationError(f"{converged.label}: a converged run keeps its states; this has none")
    times, states, commands = converged.states
    rows = range(0, len(times), SCREEN_STRIDE)
    screened = []
    for r in rows:
        est = actuator_estimates(robot, plant, states[r], commands[r])
        screened.append(max(max(e.natural_frequency, *map(abs, e.pressure_poles)) for e in est))
    order = np.argsort(screened)[::-1][:STIFF_STATES]
    modes = [(stiffest_mode(robot, plant, float(times[r]), states[r], commands[r]), r)
             for r in (list(rows)[k] for k in order)]
    mode, row = max(modes, key=lambda m: abs(m[0].eigenvalue))
    limit = stable_step("rk4", mode.eigenvalue)
    growth = {f"{f:g}": perturbation_growth(robot, plant, mode, states[row], commands[row],
                                            f * limit) for f in GROWTH_FACTORS}
    return {
        "screened_states": len(screened),
        "largest_estimate": float(max(screened)),
        "stiffest": {"time": mode.time, "eigenvalue": [mode.eigenvalue.real, mode.eigenvalue.imag],
                     "modulus": abs(mode.eigenvalue),
                     "estimates": [{"natural_frequency": e.natural_frequency,
                                    "pressure_poles": list(e.pressure_poles)}
                                   for e in mode.estimates],
                     "state": states[row].tolist(), "command": commands[row].tolist()},
        "eigen_states": [{"time": m.time, "modulus": abs(m.eigenvalue)} for m, _ in modes],
        "rk4_stable_step": limit,
        "bs3_stable_step": stable_step("bs3", mode.eigenvalue),
        "growth_per_step": growth,
    }


def analyse(path: str, runs: Mapping[tuple[str, str], RunSummary]) -> dict:
    """The study's JSON document (layout: the keys below; units in their names or the text)."""
    config = load_config(path)
    period = config["simulation"]["controller_period"]

    def of(label: str) -> list[RunSummary]:
        return [runs[(label, c)] for c in CONTROLLERS]

    converged = of("converged")
    found = {v.label: {"kind": v.kind, **compare_variant(of(v.label), converged, period)}
             for v in variants(config) if v.kind != "converged"}
    members = [v for v in found.values() if v["kind"] == "ensemble"]
    spread = {
        "cells_max_relative": max(m["cells"]["max_relative"] for m in members),
        "cells_members": [m["cells"]["max_relative"] for m in members],
        "detection_difference": max(_finite(m["detection_difference"]) for m in members),
        "trajectory": {k: max(m["trajectory"][k] for m in members)
                       for k in members[0]["trajectory"]},
        "trajectory_max": max(m["trajectory_max"] for m in members),
        "trajectory_early_max": max(m["trajectory_early_max"] for m in members),
    }
    for entry in found.values():
        entry["inside"] = bool(entry["cells"]["max_relative"] <= spread["cells_max_relative"]
                               and within_one_period(entry["detection_difference"], period))
    candidates = {k: v for k, v in found.items() if v["kind"] in ("rk4", "bs3")}
    passing = [k for k, v in candidates.items() if v["inside"]]
    chosen = min(passing, key=lambda k: candidates[k]["derivatives"]) if passing else None
    rk4 = [k for k, v in candidates.items() if v["kind"] == "rk4"]
    bs3 = [k for k, v in candidates.items() if v["kind"] == "bs3"]
    return {
        "generated": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "hydftc_version": __version__,
        "config": path,
        "controllers": list(CONTROLLERS),
        "controller_period": period,
        "converged": {"integrator": "rk4", "plant_step": CONVERGED_STEP,
                      "derivatives": sum(r.derivatives for r in converged),
                      "wall_time": sum(r.wall_time for r in converged),
                      "detection_times": {r.controller: list(r.detection) for r in converged}},
        "ensemble": {"input": f"{PERTURBED[0]}[{PERTURBED[1]}]", "changes": list(ENSEMBLE),
                     "spread": spread},
        "variants": found,
        "orders": {
            "rk4_steps": list(RK4_STEPS),
            "rk4_early": observed_orders([candidates[k]["trajectory_early_max"] for k in rk4],
                                         RK4_STEPS),
            "bs3_tolerances": list(BS3_TOLERANCES),
            "bs3_early": observed_orders([candidates[k]["trajectory_early_max"] for k in bs3],
                                         BS3_TOLERANCES),
        },
        "stability": stability(path, runs[("converged", PROPOSED)]),
        "chosen": chosen,
    }


# --------------------------------------------------------------------------- markdown
def _row(label: str, entry: Mapping[str, Any], converged_cost: int) -> list[str]:
    cells_ = entry["cells"]
    detect = entry["detection_difference"]
    return [
        label, f"{entry['derivatives'] / converged_cost:.3f}",
        f"{100 * cells_['max_relative']:.3f} ({cells_['where']})",
        "one run only" if detect is None else f"{1e3 * detect:.1f}",
        f"{math.degrees(entry['trajectory_early_max']):.2e}",
        f"{math.degrees(entry['trajectory_max']):.2e}",
        ", ".join(f"{c}: {a}/{r}" for c, (a, r) in entry["plant_steps"].items())
        if entry["kind"] == "bs3" else "-",
        "yes" if entry["inside"] else "no",
    ]


def convergence_markdown(doc: Mapping[str, Any], command: str) -> str:
    """docs/convergence.md from the study's JSON document."""
    conv = doc["converged"]
    spread = doc["ensemble"]["spread"]
    stab = doc["stability"]
    stiff = stab["stiffest"]
    period_ms = 1e3 * doc["controller_period"]
    header = ["variant", "cost (derivatives / converged solution's)",
              "max cell deviation [%] (where)",
              "max detection-time difference [ms]",
              f"max abs(q - q_conv), t < {ORDER_HORIZON:g} s [deg]",
              "max abs(q - q_conv), whole run [deg]", "BS3 steps accepted/rejected", "inside"]
    rows = [_row(k, v, conv["derivatives"]) for k, v in doc["variants"].items()]
    orders = doc["orders"]

    def fmt(values: Sequence[float | None]) -> str:
        return ", ".join("-" if v is None else f"{v:.2f}" for v in values)

    growth = ", ".join(f"{k} h_max: {v:.4f}" for k, v in stab["growth_per_step"].items())
    est = "; ".join(
        f"actuator {i + 1}: omega_h = {e['natural_frequency']:.0f} rad/s, chamber poles "
        f"{e['pressure_poles'][0]:.3g}, {e['pressure_poles'][1]:.3g} 1/s"
        for i, e in enumerate(stiff["estimates"]))
    chosen = doc["chosen"]
    lines = [
        "# Convergence of the plant integration",
        "",
        f"Generated by `{command}` (hydftc {doc['hydftc_version']}, {doc['generated']}); "
        "the numbers are in `docs/convergence.json`. Do not edit by hand.",
        "",
        f"Scenario `{doc['config']}`, controllers {', '.join(doc['controllers'])}, every "
        "controller sample recorded. Converged solution: RK4 at "
        f"{1e6 * conv['plant_step']:g} us (A51). Round-off ensemble: the converged solution with "
        f"`{doc['ensemble']['input']}` changed by "
        f"{', '.join(f'{c:+.0e}' for c in doc['ensemble']['changes'])} (relative).",
        "",
        "## Yardstick: what round-off alone moves",
        "",
        f"- largest cell deviation of a member: {100 * spread['cells_max_relative']:.3f} % "
        f"(members: {', '.join(f'{100 * v:.3f}' for v in spread['cells_members'])} %)",
        f"- largest detection-time difference: {1e3 * spread['detection_difference']:.1f} ms "
        f"(controller period {period_ms:g} ms)",
        "- max abs(q - q_conv) over [0, horizon]: " + ", ".join(
            f"{k} s: {math.degrees(v):.2e} deg" for k, v in spread["trajectory"].items()),
        "",
        "## Every variant against the converged solution",
        "",
        "Cost: plant derivative evaluations of the three runs over the converged solution's "
        "(RK4: 4 per step; BS3: 1 per sample + 3 per attempted step). *Inside*: largest cell "
        "deviation within the ensemble's largest and detection times within one controller period.",
        "",
        markdown_table(header, rows),
        "",
        "## Observed order",
        "",
        "Max abs(q - q_conv) [deg] over [0, horizon] of every candidate (the ensemble's row: "
        "round-off alone):",
        "",
        markdown_table(["variant", *(f"{h:g} s" for h in HORIZONS)], [
            ["ensemble (largest)",
             *(f"{math.degrees(v):.2e}" for v in spread["trajectory"].values())],
            *([k, *(f"{math.degrees(x):.2e}" for x in v["trajectory"].values())]
              for k, v in doc["variants"].items() if v["kind"] in ("rk4", "bs3"))]),
        "",
        f"Observed order from the error over the first {ORDER_HORIZON:g} s (before round-off "
        f"amplification): RK4 over "
        f"{', '.join(f'{1e6 * h:.3g}' for h in orders['rk4_steps'])} us: "
        f"{fmt(orders['rk4_early'])} (expected 4); BS3 error against tolerance over "
        f"{', '.join(f'{t:.0e}' for t in orders['bs3_tolerances'])}: "
        f"{fmt(orders['bs3_early'])}.",
        "",
        "## Stiffest mode and where stability ends",
        "",
        f"Screened {stab['screened_states']} states of the converged run (proposed) by the "
        f"hydraulic estimates (`hydftc.studies.stiffness`); eigenvalues of the linearised plant "
        f"at the "
        f"{len(stab['eigen_states'])} with the largest estimate. Stiffest: lambda = "
        f"{stiff['eigenvalue'][0]:.4g} {stiff['eigenvalue'][1]:+.4g}i 1/s "
        f"(|lambda| = {stiff['modulus']:.4g} 1/s) at t = {stiff['time']:.3f} s; estimates there: "
        f"{est}.",
        "",
        f"Predicted largest stable step: RK4 {1e3 * stab['rk4_stable_step']:.3f} ms, "
        f"BS3 {1e3 * stab['bs3_stable_step']:.3f} ms "
        f"({stab['rk4_stable_step'] / doc['controller_period']:.1f} controller periods for RK4). "
        f"Measured growth per RK4 step of a perturbation along that mode (nonlinear plant, "
        f"command held; above 1: unstable): {growth}.",
        "",
        "## Choice",
        "",
        (f"The cheapest variant inside the yardstick: **{chosen}** "
         f"(cost {doc['variants'][chosen]['derivatives'] / conv['derivatives']:.3f} of the "
         f"converged solution's)." if chosen else "No candidate is inside the yardstick."),
        "",
    ]
    return "\n".join(lines)


__all__ = ["CONTROLLERS", "RunSummary", "Variant", "analyse",
           "convergence_markdown", "run_study", "run_variant", "variants"]


# deprecated in 0.2.0
__getattr__ = renamed_attributes(__name__, {"REFERENCE_STEP": f"{__name__}:CONVERGED_STEP"})
