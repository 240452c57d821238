"""Evaluate the reconfiguration candidates of docs/reconfiguration.md on two fault scenarios.

Run from the repository root (about 16 runs of 30 s in the compiled loop)::

    python experiments/reconfiguration_candidates.py > /tmp/candidates.md

Candidates (all with the paper's gains, detector and identifier; none tuned):

- ``proposed``: the paper's jump of s at detection (eqs. 26, 32);
- ``warm_start``: C_t_hat starts at detection from what the matched observer has learnt,
  -x5_hat / f3 (conditioning, Hanus et al. 1987: the incoming term matches the outgoing one);
- ``blend``: first-order transfer ds/dt = (flag - s) / tau_s with tau_s = 1 / (Gamma f3^2) = 1 s,
  the identifier's own time constant (the notes' lower bound on tau_s);
- ``warm_blend``: both (the notes' rank 2);
- ``composite_cold``: the matched observer kept on the residual of the identified leakage, C_t_hat
  starting from 0 at detection (the notes' rank 1);
- ``composite``: the registered controller, composite_cold with the warm start (r_hat reset so
  that r_hat - f3 C_t_hat is continuous): both incoming states conditioned at the transfer.

For each, the three-phase targets of `hydftc.analysis.targets` (T1, T2, T3) against the paper's
three.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from hydftc.analysis.metrics import run_metrics
from hydftc.analysis.targets import check_targets
from hydftc.controllers.backstepping import SWITCH_COMPOSITE, SWITCH_ON_DETECTION
from hydftc.controllers.builtin import BacksteppingController, Variant
from hydftc.controllers.registry import default_registry
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ("configs/paper_fig.toml", "configs/paper_step.toml")
#: tau_s = 1 / (Gamma f3^2) [s]: the identifier's time constant on the leg (Gamma f3^2 ~ 1 1/s).
BLEND_TIME = 1.0
CANDIDATES = {  # name: (switch mode, blend time tau_s [s] or 0, warm start)
    "proposed": (SWITCH_ON_DETECTION, 0.0, False),
    "warm_start": (SWITCH_ON_DETECTION, 0.0, True),
    "blend": (SWITCH_ON_DETECTION, BLEND_TIME, False),
    "warm_blend": (SWITCH_ON_DETECTION, BLEND_TIME, True),
    "composite_cold": (SWITCH_COMPOSITE, 0.0, False),
    "composite": (SWITCH_COMPOSITE, 0.0, True),
}


def factory(switch: int, blend_time: float, warm: bool):
    """A controller factory of one candidate."""

    def make(context):
        law = BacksteppingController(context, Variant("candidate", switch, warm, False, ""))
        blend = -math.expm1(-context.period / blend_time) if blend_time > 0.0 else 0.0
        law.params = law.params._replace(blend=blend)
        law.reset()
        return law

    return make


def main() -> int:
    """Print one Markdown table per scenario."""
    registry = default_registry()
    for name, spec in CANDIDATES.items():
        registry.register(f"x_{name}", factory(*spec))
    for path in SCENARIOS:
        config = load_config(ROOT / path)
        scenario = build_scenario(config)
        names = tuple(a.name for a in scenario.robot.valve_actuators)
        results = {}
        for name in ("bc2", "bca", *[f"x_{c}" for c in CANDIDATES]):
            run = run_closed_loop(scenario, name, registry=registry)
            results[name.removeprefix("x_")] = run_metrics(run.trace, config, names)
            print(f"{path}: {name} done", file=sys.stderr, flush=True)
        print(f"\n#### {path}\n")
        n = len(names)
        head = ["candidate", "T1", "T2", "T3"]
        head += [f"peak j{j + 1} after {a} [deg]" for a in names for j in range(n)]
        head += [f"faulty rmse j{j + 1} [deg]" for j in range(n)]
        print("| " + " | ".join(head) + " |\n|" + "---|" * len(head))
        for cand in ("bc2", "bca", *CANDIDATES):
            m = results[cand]
            if cand in ("bc2", "bca"):
                counts = ["-", "-", "-"]
            else:
                checks = check_targets({**results, cand: m}, cand)
                counts = [f"{sum(c.passed for c in checks if c.claim.startswith(t))}/"
                          f"{sum(c.claim.startswith(t) for c in checks)}"
                          for t in ("T1", "T2", "T3")]
            peaks = [f"{p:.3f}" for t in m.faults.transient for p in t.peaks]
            rmse = [f"{s.rmse:.4f}" for s in m.faulty]
            print("| " + " | ".join([cand, *counts, *peaks, *rmse]) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
