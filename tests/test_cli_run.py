"""The ``hydftc run`` command (hydftc.cli.run): one controller, its tables, its end stops."""

import json

from command_line import CONFIG, REPO, TINY, assert_one_line_error, run_main
from short_scenarios import PAPER_FIG

import hydftc
from hydftc import load_config, load_run
from hydftc.cli import run
from hydftc.core.errors import SimulationError
from hydftc.studies import comparison

LIMIT = [  # a broken differentiator drives the knee onto its end stop at 1.35 s
    "--set", "controller.rate_differentiator.lipschitz=1e30",
    "--set", "simulation.duration=1.5",
    "--set", "metrics.healthy_window=[0.5, 1.0]",
    "--set", "metrics.faulty_window=[1.0, 1.5]",
]


def test_run_one_controller(tmp_path):
    path = tmp_path / "run.json"
    code, out, err = run_main(["run", CONFIG, "--controller", "bc2", "--json", str(path), *TINY])
    assert code == 0, err
    assert "Table 3. Maximum of the tracking errors [deg]" in out
    assert "cells: ours\n" in out  # not the paper's scenario: no paper column
    assert "real-time factor:" in out
    doc = json.loads(path.read_text())
    assert list(doc["controllers"]) == ["bc2"] and doc["orderings"] == []


def test_configs_and_robots_are_found_by_name(tmp_path):
    code, out, err = run_main(["run", "paper_tables", "--controller", "bc2", *TINY])
    assert code == 0, err
    code, _, err = run_main(["run", "paper_table", "--controller", "bc2"])
    assert code == 2 and "'paper_table' is neither a file nor a shipped config; shipped: " in err
    assert "paper_fig, paper_sensitivity, paper_step, paper_tables" in err
    assert hydftc.load_robot("hyq_leg").joint_names == ("hip_fe", "knee_fe")


def test_run_names_the_cylinders_of_each_valve_group():
    """`hydftc run` prints a valve group with its cylinders (one pressure pair, A104)."""
    excavator = load_config(REPO / "configs" / "excavator.toml")
    assert run.valve_groups_text(excavator).endswith(": boom_valve (boom_left, boom_right)")
    assert run.valve_groups_text(load_config(CONFIG)) == ""  # the leg: a valve per cylinder


def test_end_stop_stops_the_run_with_exit_1():
    code, out, err = run_main(["run", str(PAPER_FIG), "--controller", "proposed", *LIMIT])
    assert_one_line_error(code, out, err, 1, "proposed: simulation stopped at t = 1.34")
    assert "actuator 'knee_cylinder' hit its extended end stop" in err


def test_run_on_the_end_stop_warns():
    code, out, err = run_main(["run", str(PAPER_FIG), "--controller", "proposed", *LIMIT,
                               "--set", "simulation.on_limit=continue"])
    assert code == 0, err
    (line,) = err.strip().splitlines()
    assert line.startswith("hydftc: warning: proposed: 1 end-stop contact(s): first "
                           "'knee_cylinder' extended at t = 1.34")


def test_run_without_faults_saves_its_record(tmp_path):
    """``run --set 'faults=[]' --out DIR``: a record with no fault column, loaded back."""
    code, out, err = run_main(["run", CONFIG, "--controller", "proposed", "--out",
                               str(tmp_path), *TINY[:-2], "--set", "faults=[]"])
    assert code == 0, err
    assert f"wrote {tmp_path / 'proposed.h5'}" in out
    loaded = load_run(tmp_path / "proposed.h5")
    assert loaded.config["faults"] == []
    assert loaded.trace.fault_value.shape == (len(loaded.trace.time), 0)
    assert not [c for c in loaded.to_pandas().columns if c.startswith("fault[")]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["proposed.h5"]


def test_run_without_samples_is_one_line(tmp_path):
    """A run too short for one controller sample stops at its metrics windows, in one line."""
    short = ["--set", "simulation.duration=5e-5", "--set", "metrics.healthy_window=[0.0, 1e-5]",
             "--set", "metrics.faulty_window=[2e-5, 5e-5]", "--set", "faults=[]"]
    code, out, err = run_main(["run", CONFIG, "--controller", "bc2", "--out", str(tmp_path),
                               *short])
    assert_one_line_error(code, out, err, 2, "metrics.healthy_window = [0.0, 1e-05] s holds "
                          "no controller sample (the run has no sample)")


def test_the_reference_backend_runs_the_oracle_with_a_one_line_notice(monkeypatch):
    seen = []

    def record(config, controller, backend, **_):
        seen.append(backend)
        raise SimulationError(f"{controller}: stopped here")

    monkeypatch.setattr(comparison, "run_controller", record)
    code, _, err = run_main(["run", CONFIG, "--controller", "proposed", "--backend",
                             "reference", *TINY])
    assert (code, seen) == (1, ["oracle"])
    assert err.splitlines()[0] == (
        "hydftc: warning: --backend reference is deprecated; use --backend oracle")


def test_run_a_law_by_module_and_attribute(monkeypatch):
    """``--controller module:attribute`` runs a plain-Python law (examples/pd_pressure.py)."""
    monkeypatch.syspath_prepend(str(REPO / "examples"))
    for backend in ("compiled", "python"):
        code, out, err = run_main(["run", CONFIG, "--controller", "pd_pressure:pd_pressure",
                                   "--backend", backend, "--set", "simulation.duration=0.02",
                                   "--set", "metrics.healthy_window=[0.0, 0.01]",
                                   "--set", "metrics.faulty_window=[0.01, 0.02]", "--set",
                                   "faults=[]", "--set", "controller.params.kp=150.0"])
        assert code == 0, err
        assert "real-time factor:" in out


@hydftc.controllers.law(params={"gain": ()})
def uncompilable(t, q, p1, p2, u, state, params):
    """Writes its commands, then calls what numba cannot type."""
    u[:] = params.gain
    print(object())


def test_a_law_numba_cannot_compile_is_one_line():
    code, out, err = run_main(["run", CONFIG, "--controller", "test_cli_run:uncompilable",
                               "--set", "controller.params.gain=1.0", *TINY])
    line = uncompilable.function.__code__.co_firstlineno + 4  # counted from the decorator
    assert_one_line_error(code, out, err, 2, f"test_cli_run.py, line {line}: ")
    assert err.strip().endswith("; --backend python runs it uncompiled")
