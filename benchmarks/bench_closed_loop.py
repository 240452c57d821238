"""Closed-loop speed benchmark (a script, not a test): `python benchmarks/bench_closed_loop.py`.

For the HyQ leg (configs/paper_tables.toml, proposed controller), the same leg with one fault of
every built-in type active at once (``hyq_faults``: the paper's two leakage faults replaced by
`ALL_FAULTS`), the leg standing on its floor (configs/leg_contact.toml: ``hyq_contact``, and
``hyq_stance``, the same run without the floor, its per-step cost's yardstick), the same leg
following the paper's motion as a table (``hyq_table``: a 10 ms CSV written by
`table_reference`, interpolated by the quintic spline; 2026-12-22 on the shared VM: 8.8 us/step
beside 11.0 us/step of ``hyq_leg``, the two runs back to back) and the 3-DOF test
chain (benchmarks/planar3.toml) it prints, side by side per
backend (compiled, python, oracle): real-time factor, microseconds per controller step (loop
wall time / samples), microseconds per plant-derivative evaluation (compiled: a compiled loop of
`plant_derivative` calls; oracle: `oracle_derivative` called from Python), peak memory of the
process after the runs (before the derivative timing compiles its own loop) and, once per case, the
first-run compile time (fresh, empty NUMBA_CACHE_DIR and HYDFTC_CACHE_DIR). Every measurement runs
in its own subprocess, so peak memory (`ru_maxrss`) is that of one run with its record. The python
and oracle backends run a short duration and their real-time factors are extrapolated (they are
linear in the duration). ``fig_bc2`` and ``fig_law`` run the paper's figure scenario
(configs/paper_fig.toml) with ``bc2`` and with the example law written in plain Python
(examples/pd_pressure.py, `hydftc.controllers.law`): the law's real-time factor beside bc2's.
``--sections python,env`` times the Python loop with a law returning a
constant (microseconds per controller sample) and the Gymnasium environment (steps per second at
a 1 ms action period), both on the leg of configs/paper_fig.toml at rest.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
# One fault of every built-in type, all active in the second half of a 100 s run.
ALL_FAULTS = {"faults": [
    {"type": "internal_leakage", "actuator": "hip_cylinder", "onset": 40.0, "magnitude": 1.5e-9},
    {"type": "external_leakage", "actuator": "knee_cylinder", "onset": 50.0,
     "magnitude": 0.7e-9},
    {"type": "supply_pressure_drop", "supply": "main", "onset": 30.0, "magnitude": 1.84e6},
    {"type": "valve_gain_loss", "actuator": "knee_cylinder", "onset": 20.0, "magnitude": 0.9},
    {"type": "valve_bias", "actuator": "hip_cylinder", "onset": 25.0, "magnitude": 0.23},
    {"type": "position_sensor", "joint": "hip_fe", "profile": "step", "onset": 35.0,
     "magnitude": 0.005},
    {"type": "pressure_sensor", "actuator": "knee_cylinder", "chamber": "rod", "mode": "gain",
     "profile": "step", "onset": 45.0, "magnitude": -0.05},
]}
PAPER = REPO / "configs" / "paper_tables.toml"
FIGURE = REPO / "configs" / "paper_fig.toml"  # the paper run of the example law (issue 24)
EXAMPLES = REPO / "examples"  # examples/pd_pressure.py, put on the subprocesses' PYTHONPATH
# The leg standing on the floor (issue 23), and the same run without the floor.
STANCE = REPO / "configs" / "leg_contact.toml"
# The paper's motion as a table (`table_reference`): q_d = offset - amplitude cos(2 pi t / 1.5 s),
# at rest at t = 0, sampled every TABLE_STEP for TABLE_PERIODS periods, then held.
TABLE_FILE = Path(tempfile.gettempdir()) / "hydftc_bench_hyq_table.csv"
TABLE_STEP = 0.01  # [s]
TABLE_PERIODS = 66  # 99 s of the 100 s run
# Today's integration before issue 15 (RK4 at 50 us): measured beside the default in one run.
TODAY = {"simulation.integrator": "rk4", "simulation.plant_step": 5e-5}
# The supply model of configs/supply_limited.toml (issue 23): Ps a plant state, the leg's
# chambers cavitating (the default; the paper's config switches it off); per-step cost against
# hyq_leg's.
SUPPLY = {"simulation.cavitation": True, "supply.model": "pump",
          "supply.pump_displacement": 1.5915e-7, "supply.pump_speed": 157.08,
          "supply.relief_pressure": 15.5e6,
          "supply.relief_gain": 5.0e-11, "supply.accumulator_volume": 7.5e-5,
          "supply.accumulator_precharge": 10.0e6, "supply.line_volume": 1.0e-4}
CASES = (  # (label, config, {backend: simulated duration [s]}, overrides)
    ("hyq_leg", PAPER, {"compiled": 100.0, "python": 0.5, "oracle": 0.1}, {}),
    ("hyq_supply", PAPER, {"compiled": 100.0}, SUPPLY),
    ("hyq_today", PAPER, {"compiled": 100.0}, TODAY),
    ("hyq_faults", PAPER, {"compiled": 100.0}, ALL_FAULTS),
    ("hyq_stance", STANCE, {"compiled": 30.0}, {"contact": []}),
    ("hyq_contact", STANCE, {"compiled": 30.0}, {}),
    # the isolating diagnoser online beside the law (issue 22: at most 1.5x hyq_leg per step)
    ("hyq_bank", PAPER, {"compiled": 100.0}, {"diagnosis.diagnoser": "residual_bank"}),
    ("hyq_table", PAPER, {"compiled": 100.0},
     {"reference": {"kind": "table", "file": str(TABLE_FILE)}}),
    ("planar3", REPO / "benchmarks" / "planar3.toml",
     {"compiled": 10.0, "python": 0.5, "oracle": 0.1}, {}),
    ("p3_today", REPO / "benchmarks" / "planar3.toml", {"compiled": 10.0}, TODAY),
    ("chain6", REPO / "benchmarks" / "chain6.toml", {"compiled": 10.0}, {}),
    ("fig_bc2", FIGURE, {"compiled": 30.0}, {}),
    ("fig_law", FIGURE, {"compiled": 30.0, "python": 0.5}, {}),
    ("c6_today", REPO / "benchmarks" / "chain6.toml", {"compiled": 10.0}, TODAY),
)
STUDY = REPO / "configs" / "sweep_leakage.toml"  # the example 378-run study (README)
CONTROLLER = "proposed"
#: Cases of another controller than CONTROLLER: bc2, and the README's example law written in
#: plain Python (examples/pd_pressure.py), compiled into the loop by hydftc.controllers.law.
CASE_CONTROLLERS = {"fig_bc2": "bc2", "fig_law": "pd_pressure:pd_pressure"}
HEALTHY_END = 4.0  # [s] latest end of the healthy window: the cases' first onset is at 4 s
DERIVATIVE_CALLS = 1_000_000  # plant_derivative evaluations timed per case
ORACLE_CALLS = 2_000  # oracle_derivative evaluations timed per case
REPEATS = 3  # compiled and python runs per case; the fastest is reported (a shared VM)
WARM_DURATION = 0.01  # [s] run that compiles (or loads) the kernels before timing
# The leg at rest, without external force or matched disturbance: a constant command (zero)
# holds it, so the Python loop's overhead and the environment's steps can be timed without a law.
AT_REST = {"simulation.initial_velocity": "rest", "disturbances.external_force": [0.0, 0.0, 0.0],
           "disturbances.matched.amplitudes": [0.0, 0.0]}
PAPER_FIG = REPO / "configs" / "paper_fig.toml"
PYTHON_DURATION = 2.0  # [s] simulated by the constant law on the Python loop (10,000 samples)
ENV_STEPS = 20_000  # environment steps of 1 ms timed


def table_reference(path: Path = TABLE_FILE) -> Path:
    """Write the tabulated reference of the ``hyq_table`` case (time, hip_fe, knee_fe)."""
    import numpy as np

    period = 1.5  # [s], the paper's
    t = np.arange(0.0, TABLE_PERIODS * period + TABLE_STEP / 2, TABLE_STEP)  # (k,) [s]
    shape = -0.5 * np.cos(2.0 * np.pi * t / period)  # [rad], amplitude 0.5 as the paper's
    rows = np.column_stack([t, -0.2 + shape, 1.4 + shape])
    np.savetxt(path, rows, delimiter=",", header="time,hip_fe,knee_fe", comments="")
    return path


def _overrides(duration: float, extra: dict) -> dict:
    """Shorten a scenario (duration and metric windows inside it), plus a case's overrides."""
    return {
        "simulation.duration": duration,
        # before every fault onset of the cases (>= 4 s): a healthy window may not hold one
        "metrics.healthy_window": [0.0, min(duration / 2, HEALTHY_END)],
        "metrics.faulty_window": [duration / 2, duration],
        **extra,
    }


def _measure(config_path: str, backend: str, duration: float, extra: dict,
             controller: str = CONTROLLER) -> dict:
    """One case in this process: compile / warm-up time, loop timing, derivative timing."""
    import numpy as np

    from hydftc.simulation.config import load_config
    from hydftc.simulation.runner import loop_settings, run_closed_loop
    from hydftc.simulation.setup import build_scenario

    start = time.perf_counter()
    run_closed_loop(build_scenario(load_config(config_path, _overrides(WARM_DURATION, extra))),
             controller, backend)
    warm = time.perf_counter() - start
    own, workers = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                        resource.RUSAGE_CHILDREN))
    config = load_config(config_path, _overrides(duration, extra))
    scenario = build_scenario(config)
    repeats = 1 if backend == "oracle" else REPEATS
    # one run's record alive at a time, as in a user's run: peak memory is that of one run
    walls, ran = zip(*(_wall_and_backend(run_closed_loop(scenario, controller, backend))
                       for _ in range(repeats)))
    samples = loop_settings(config).samples
    n = scenario.robot.n
    x, u = scenario.initial_state.copy(), np.full(n, 0.5)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # before the timing
    timing = _oracle_derivative_time if backend == "oracle" else _derivative_time
    return {
        "warm_up_s": warm,
        "warm_up_cpu_s": own.ru_utime + own.ru_stime,  # imports included
        "worker_cpu_s": workers.ru_utime + workers.ru_stime,  # compile workers (A98)
        "worker_peak_mb": workers.ru_maxrss / 1024.0,
        "wall_s": min(walls),
        "backend": ran[0],  # what ran: a law without a compiled form runs on python
        "rtf": duration / min(walls),
        "us_per_step": min(walls) / samples * 1e6,
        "us_per_derivative": timing(scenario, x, u) * 1e6,
        "peak_mb": peak_mb,
    }


def _wall_and_backend(result) -> tuple[float, str]:
    return result.wall_time, result.backend


def _derivative_time(scenario, x, u) -> float:
    """Seconds per compiled plant-derivative evaluation, in a compiled loop (best of 3)."""
    import numpy as np

    from hydftc.compiler.jit import loop
    from hydftc.plant import compile_plant, make_workspace, plant_derivative

    @loop  # compiled as the closed loop is (no reference counting; plant_derivative inlined)
    def derivative_loop(params, work, x, u, out, calls):
        for k in range(calls):
            plant_derivative(params, work, k * 1e-7, x, u, out)

    params = compile_plant(scenario.plant)
    work, out = make_workspace(params), np.zeros(x.shape[0])
    derivative_loop(params, work, x, u, out, 10)
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        derivative_loop(params, work, x, u, out, DERIVATIVE_CALLS)
        best = min(best, (time.perf_counter() - start) / DERIVATIVE_CALLS)
    return best


def _oracle_derivative_time(scenario, x, u) -> float:
    """Seconds per Pinocchio oracle-derivative evaluation, called from Python."""
    from hydftc.plant import make_workspace, oracle_derivative

    work = make_workspace(scenario.plant)
    start = time.perf_counter()
    for k in range(ORACLE_CALLS):
        oracle_derivative(scenario.robot, scenario.plant, work, k * 1e-7, x, u)
    return (time.perf_counter() - start) / ORACLE_CALLS


def _subprocess(config: Path, backend: str, duration: float, cache_dir: str | None,
                extra: dict, controller: str = CONTROLLER) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(EXAMPLES), env.get("PYTHONPATH")) if p)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
        env["HYDFTC_CACHE_DIR"] = cache_dir
    cmd = [sys.executable, __file__, "--one", str(config), backend, str(duration),
           json.dumps(extra), controller]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _cli_wall(arguments: list[str]) -> float:
    """Wall time [s] of one `hydftc` command in a fresh interpreter, start-up included."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hydftc.cli", *arguments], check=True,
                   capture_output=True, text=True)
    return time.perf_counter() - start


def _set_arguments(overrides: dict) -> list[str]:
    return [part for key, value in overrides.items() for part in ("--set", f"{key}={value}")]


def compare_section(repeats: int) -> None:
    """`hydftc compare configs/paper_tables.toml`, warm, best of `repeats`; start-up parts."""
    python = [sys.executable, "-c"]
    for label, extra in (("default", {}), ("today", TODAY)):
        command = ["compare", str(PAPER), *_set_arguments(extra)]
        _cli_wall(command)  # warm-up: a build without caches compiles here, not in the timing
        walls = [_cli_wall(command) for _ in range(repeats)]
        print(f"compare {label:<8} wall {min(walls):.2f} s (best of {repeats}; "
              f"all {', '.join(f'{w:.2f}' for w in walls)})")
    for what, code in (("interpreter", "pass"), ("import hydftc.cli", "import hydftc.cli"),
                       ("+ build_scenario", _STARTUP.format(prepare="")),
                       ("+ load 3 loops", _STARTUP.format(prepare=_PREPARE))):
        walls = []
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run([*python, code], check=True, capture_output=True)
            walls.append(time.perf_counter() - start)
        print(f"start-up: {what:<20} {min(walls):.2f} s (best of {repeats})")


_STARTUP = ("import hydftc.cli\nfrom hydftc.simulation.config import load_config\n"
            "from hydftc.simulation import build_scenario\n"
            f"s = build_scenario(load_config({str(PAPER)!r}))\n{{prepare}}")
_PREPARE = ("from hydftc.simulation.runner import prepare\n"
            "[prepare(s, c) for c in ('proposed', 'bc2', 'bca')]")


def _constant_registry(valves: int):
    """A registry holding "constant": a Python law returning zero volts (no estimates)."""
    import numpy as np

    from hydftc.controllers import Controller, ControllerRegistry

    class Constant(Controller):
        def __init__(self) -> None:
            self.u = np.zeros(valves)

        def reset(self) -> None:
            pass

        def step(self, t, q, p1, p2):
            return self.u

    registry = ControllerRegistry()
    registry.register("constant", lambda context: Constant())
    return registry


def python_section(repeats: int) -> None:
    """The Python loop's cost per controller sample with a law returning a constant (the leg).

    Wall time and this process's CPU time per sample (on a shared machine the CPU time is the
    one-core figure); both include the compiled plant's own work per sample.
    """
    from hydftc.simulation.config import load_config
    from hydftc.simulation.runner import prepare
    from hydftc.simulation.setup import build_scenario

    scenario = build_scenario(load_config(PAPER_FIG, _overrides(PYTHON_DURATION, AT_REST)))
    registry = _constant_registry(len(scenario.robot.valve_actuators))
    walls, cpus = [], []
    for _ in range(repeats):
        run = prepare(scenario, "constant", "python", registry)
        wall, cpu = time.perf_counter(), time.process_time()
        run.loop(*run.arguments)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    samples = run.settings.samples
    print(f"python loop, constant law, hyq leg: {min(walls) / samples * 1e6:.1f} us per sample "
          f"wall, {min(cpus) / samples * 1e6:.1f} us CPU (best of {repeats}, {samples} samples)")


def env_section(repeats: int) -> None:
    """Gymnasium environment steps per second, 1 ms action period, the leg (paper_fig), u = 0."""
    import numpy as np

    from hydftc.envs import HydraulicManipulatorEnv

    duration = ENV_STEPS * 1e-3
    env = HydraulicManipulatorEnv(PAPER_FIG, overrides=_overrides(duration, AT_REST),
                                  action_period=1e-3)
    action = np.zeros(env.action_space.shape)
    walls, cpus = [], []
    for seed in range(repeats):
        env.reset(seed=seed)
        wall, cpu = time.perf_counter(), time.process_time()
        for _ in range(ENV_STEPS):
            env.step(action)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    print(f"environment, 1 ms action period, hyq leg: {ENV_STEPS / min(walls):,.0f} steps/s wall, "
          f"{ENV_STEPS / min(cpus):,.0f} steps/s CPU (best of {repeats}, {ENV_STEPS} steps)")


def sweep_section(repeats: int, settings: list[str]) -> None:
    """The example study (configs/sweep_leakage.toml), runs per minute on the cores, warm."""
    text = STUDY.read_text().replace('base = "paper_tables.toml"', f'base = "{PAPER}"')
    for label, extra in (("default", {}), ("today", TODAY)):
        if label not in settings:
            continue
        lines = "".join(f'"{key}" = {json.dumps(value)}\n' for key, value in extra.items())
        with tempfile.TemporaryDirectory() as tmp:
            study = Path(tmp) / "study.toml"
            study.write_text(text.replace("[overrides]\n", "[overrides]\n" + lines, 1))
            runs = len(subprocess.run(
                [sys.executable, "-m", "hydftc.cli", "sweep", str(study), "--dry-run"],
                check=True, capture_output=True, text=True).stdout.strip().splitlines()) - 1
            walls = []
            for k in range(repeats):
                walls.append(_cli_wall(["sweep", str(study), "--out", f"{tmp}/out{k}"]))
        print(f"sweep {label:<8} {runs} runs, wall {min(walls):.1f} s: "
              f"{runs / min(walls) * 60:.0f} runs per minute on {os.cpu_count()} cores "
              f"(best of {repeats})")


def main(sections: list[str], repeats: int, cases: list[str],
         sweep_settings: list[str]) -> None:
    """Print the table of every case and backend, then the first-run compile times."""
    if "python" in sections:
        python_section(repeats)
    if "env" in sections:
        env_section(repeats)
    if "compare" in sections:
        compare_section(repeats)
    if "sweep" in sections:
        sweep_section(repeats, sweep_settings)
    if "cases" not in sections:
        return
    print(f"{'case':<10} {'backend':<9} {'sim [s]':>8} {'wall [s]':>9} {'RTF':>8} "
          f"{'us/step':>9} {'us/deriv':>9} {'peak MB':>8}")
    compile_times = {}
    table_reference()
    for label, config, durations, extra in CASES:
        if cases and label not in cases:
            continue
        if "cold" in sections:
            with tempfile.TemporaryDirectory() as empty_cache:  # first run: compile everything
                first = _subprocess(config, "compiled", WARM_DURATION, empty_cache, extra,
                                    CASE_CONTROLLERS.get(label, CONTROLLER))
            compile_times[label] = first
        for backend, duration in durations.items():
            r = _subprocess(config, backend, duration, None, extra,
                            CASE_CONTROLLERS.get(label, CONTROLLER))
            note = "" if backend == "compiled" else "  (RTF extrapolated from the short run)"
            print(f"{label:<10} {r['backend']:<9} {duration:>8.1f} {r['wall_s']:>9.3f} "
                  f"{r['rtf']:>8.2f} {r['us_per_step']:>9.2f} {r['us_per_derivative']:>9.3f} "
                  f"{r['peak_mb']:>8.0f}{note}")
    for label, first in compile_times.items():
        print(f"{label}: first run on empty caches (NUMBA_CACHE_DIR, HYDFTC_CACHE_DIR) "
              f"{first['warm_up_s']:.1f} s, peak memory {first['peak_mb']:.0f} MB; CPU "
              f"{first['warm_up_cpu_s']:.1f} s here (imports included) and "
              f"{first['worker_cpu_s']:.1f} s in compile workers (peak "
              f"{first['worker_peak_mb']:.0f} MB)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", nargs=5,
                        metavar=("CONFIG", "BACKEND", "DURATION", "OVERRIDES", "CONTROLLER"),
                        help=argparse.SUPPRESS)
    parser.add_argument("--sections", default="cases,compare,sweep",
                        help="comma-separated: cases, compare, sweep, cold (first-run compile "
                        "times), python (the Python loop's cost with a constant law), env (the "
                        "Gymnasium environment's steps per second); default: cases,compare,sweep")
    parser.add_argument("--repeats", type=int, default=REPEATS,
                        help=f"repeats of compare and sweep, the best reported ({REPEATS})")
    parser.add_argument("--cases", default="", help="comma-separated case labels (default: all)")
    parser.add_argument("--sweep-settings", default="default,today",
                        help="which of default, today the sweep section runs (default: both)")
    args = parser.parse_args()
    if args.one:
        config, backend, duration, extra, controller = args.one
        print(json.dumps(_measure(config, backend, float(duration), json.loads(extra),
                                  controller)))
    else:
        main(args.sections.split(","), args.repeats, [c for c in args.cases.split(",") if c],
             args.sweep_settings.split(","))
