"""Reference trajectories of the paper's three controllers, committed as tests/data/.

`tests/test_controllers_composite.py` compares fresh runs of the scenario below with them, at the
round-off yardstick of docs/convergence.md. Regenerate them only for an intended change of the
paper's controllers or of the plant (say in the commit what moved, and by how much)::

    python tests/paper_reference.py

It runs the three controllers (a few seconds once compiled) and rewrites `PATH`: per controller,
every `STRIDE`-th record row of the time and of each of `SIGNALS`, and the package versions that
produced them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from short_scenarios import PAPER_FIG, SHORT_FIG

from hydftc import RunResult, build_scenario, load_config, simulate
from hydftc.results.record import versions

PATH = Path(__file__).parent / "data" / "paper_controllers.npz"
CONTROLLERS = ("proposed", "bc2", "bca")
# SHORT_FIG with the plant integration the reference was first measured with (RK4 at 50 us, the
# composite controller's time; the default since issue 15 is A56's).
RK4_50US = {"simulation.integrator": "rk4", "simulation.plant_step": 5e-5}
OVERRIDES = {**SHORT_FIG, **RK4_50US}
#: Compared `Trace` fields: q, P1, P2, u and the estimates x4_hat, x5_hat, C_t_hat.
SIGNALS = ("position", "pressure_cap", "pressure_rod", "command", "mismatched_estimate",
           "matched_estimate", "leakage_estimate")
#: Record rows kept: every STRIDE-th (2 ms at the 1 ms record period; 200 of the 400 rows).
STRIDE = 2


def run(controller: str) -> RunResult:
    """One run of the reference scenario."""
    return simulate(build_scenario(load_config(PAPER_FIG, OVERRIDES)), controller)


def samples(result: RunResult) -> dict[str, np.ndarray]:
    """The kept rows of a run: "time" (R,) [s] and each of `SIGNALS` (R, columns)."""
    trace = result.trace
    return {"time": trace.time[::STRIDE],
            **{name: getattr(trace, name)[::STRIDE] for name in SIGNALS}}


def load(path: Path = PATH) -> dict[str, dict[str, np.ndarray]]:
    """The stored samples: controller -> `samples` of its reference run."""
    with np.load(path) as data:
        return {c: {key: data[f"{c}.{key}"] for key in ("time", *SIGNALS)}
                for c in CONTROLLERS}


def made_with(path: Path = PATH) -> dict[str, str]:
    """The package versions that produced the stored samples."""
    with np.load(path) as data:
        return json.loads(str(data["versions"]))


def write(path: Path = PATH) -> Path:
    """Run the three controllers and store their samples at `path` (compressed .npz)."""
    arrays = {"versions": np.array(json.dumps(versions()))}
    for controller in CONTROLLERS:
        for key, values in samples(run(controller)).items():
            arrays[f"{controller}.{key}"] = values
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    return path


if __name__ == "__main__":
    written = write()
    print(f"wrote {written} ({written.stat().st_size / 1e3:.0f} kB)")
