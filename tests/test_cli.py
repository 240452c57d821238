"""The hydftc console script: help, error paths, one real tiny comparison."""

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import hydftc
from hydftc import cli, load_config
from hydftc.core.errors import ConfigError, SimulationError
from hydftc.simulation import build_scenario

REPO = Path(__file__).parent.parent
CONFIG = str(Path(__file__).parent.parent / "configs" / "paper_tables.toml")
# A 0.3 s scenario with both windows, both fault onsets and their detection inside it.
TINY = [
    "--set", "simulation.duration=0.3",
    "--set", "metrics.healthy_window=[0.05, 0.1]",
    "--set", "metrics.faulty_window=[0.2, 0.3]",
    "--set", "metrics.transient_window=0.05",
    "--set", "controller.detection_ignore_until=0.05",
    "--set", 'faults=[{actuator="hip_cylinder", onset=0.1, final=1.5e-9},'
             ' {actuator="knee_cylinder", onset=0.15, final=0.7e-9}]',
]


def run_main(argv):
    """main(argv) with stdout / stderr captured: (code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def tiny_compare(tmp_path_factory):
    """One real `compare --json` of all three controllers (shared by the tests below)."""
    path = tmp_path_factory.mktemp("compare") / "out" / "compare.json"
    code, out, err = run_main(["compare", CONFIG, "--jobs", "2", "--json", str(path), *TINY])
    return code, out, err, path


def assert_one_line_error(code, out, err, expected_code, match):
    assert code == expected_code
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("hydftc: error: ")
    assert match in lines[0]
    assert "Traceback" not in err + out


@pytest.mark.parametrize("command", [[], ["run"], ["compare"], ["reproduce"]])
def test_help(command):
    code, out, _ = run_main([*command, "--help"])
    assert code == 0
    assert "usage: hydftc" in out


def test_console_entry_point():
    done = subprocess.run([sys.executable, "-m", "hydftc.cli", "--help"], capture_output=True,
                          text=True, check=False, timeout=120)
    assert done.returncode == 0, done.stderr
    for command in ("run", "compare", "reproduce"):
        assert command in done.stdout


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["run", "missing.toml", "--controller", "proposed"], "cannot read configuration"),
        (["run", CONFIG, "--controller", "bc3"], "Did you mean 'bc2'"),
        (["compare", CONFIG, "--controllers", "proposed,bc3"], "Did you mean 'bc2'"),
        (["compare", CONFIG, "--controllers", " , "], "names no controller"),
        (["run", CONFIG, "--controller", "bc2", "--set", "simulation.duratoin=1.0"],
         "did you mean 'duration'"),
        (["compare", CONFIG, "--set", "simulation.duration=-1.0"], "out of range"),
        (["compare", CONFIG, "--set", "simulation.duration"], "must look like KEY=VALUE"),
        (["compare", CONFIG, "--set", "metrics.healthy_window=[1.0,"], "not valid TOML"),
        (["compare", CONFIG, "--jobs", "0"], "must be a positive integer"),
        (["run", CONFIG, "--controller", "bc2", "--backend", "matlab"], "invalid choice"),
        (["frobnicate"], "invalid choice"),
        ([], "required: COMMAND"),
    ],
)
def test_bad_input(argv, match):
    assert_one_line_error(*run_main(argv), 2, match)


def test_scenario_errors_stop_a_parallel_compare_in_one_line():
    # The fault's actuator is only checked when the scenario is built (once, before workers).
    bad = ["--set", 'faults=[{actuator="elbow", onset=0.15, final=1e-9}]']
    code, _, err = run_main(["compare", CONFIG, "--jobs", "2", *TINY[:6], *bad])
    assert code == 2
    last = err.splitlines()[-1]
    assert last.startswith("hydftc: error: ") and "faults[0].actuator = 'elbow'" in last
    assert "Traceback" not in err


def test_simulation_error_exits_1(monkeypatch):
    def diverge(config, controller, backend):
        raise SimulationError(f"{controller}: pressure P1 of hip_cylinder left [Pr, Ps]")

    monkeypatch.setattr(cli, "run_scenario", diverge)
    code, out, err = run_main(["compare", CONFIG, "--jobs", "1", *TINY])
    assert code == 1
    assert err.splitlines()[-1] == (
        "hydftc: error: proposed: pressure P1 of hip_cylinder left [Pr, Ps]")
    assert "Traceback" not in err


def test_the_reference_backend_runs_the_oracle_with_a_one_line_notice(monkeypatch):
    seen = []

    def record(config, controller, backend, **_):
        seen.append(backend)
        raise SimulationError(f"{controller}: stopped here")

    monkeypatch.setattr(cli, "run_controller", record)
    code, _, err = run_main(["run", CONFIG, "--controller", "proposed", "--backend",
                             "reference", *TINY])
    assert (code, seen) == (1, ["oracle"])
    assert err.splitlines()[0] == (
        "hydftc: warning: --backend reference is deprecated; use --backend oracle")


def _tables(out: str) -> str:
    """A comparison's printed output without its real-time factors (wall-clock figures)."""
    return "\n".join(line for line in out.splitlines() if "real-time factor" not in line)


def test_serial_and_parallel_compare_print_the_same_tables(tiny_compare):
    _, parallel, _, _ = tiny_compare  # --jobs 2
    code, serial, err = run_main(["compare", CONFIG, "--jobs", "1", *TINY])
    assert code == 0, err
    assert _tables(serial) == _tables(parallel)
    assert "Table 3." in serial and "real-time factor: proposed" in serial


def test_default_jobs_one_process_per_run_unless_one_core():
    assert cli.default_jobs(3, cpus=2) == 3  # shared cores: 1.5 run times, not 2 rounds
    assert cli.default_jobs(3, cpus=8) == 3
    assert cli.default_jobs(3, cpus=1) == 1  # the serial path, in-process
    assert cli.default_jobs(1, cpus=4) == 1


def test_compare_builds_its_scenario_once(monkeypatch):
    built = []

    def counted(config, robot=None):
        built.append(config["robot"]["urdf"])
        return build_scenario(config, robot)

    monkeypatch.setattr(cli, "build_scenario", counted)
    monkeypatch.setattr(cli, "run_scenario", lambda scenario, name, backend: name)
    results = cli.run_all(load_config(CONFIG), ["proposed", "bc2", "bca"], jobs=1)
    assert results == {"proposed": "proposed", "bc2": "bc2", "bca": "bca"}
    assert len(built) == 1


def test_importing_the_cli_leaves_the_heavy_packages_out():
    """Structural, not timed: viewers, plotting, clusters and records load where they are used."""
    heavy = ("meshcat", "matplotlib", "dask", "distributed", "h5py", "pandas", "scipy.linalg")
    code = f"import sys, hydftc.cli; print(sorted(m for m in {heavy!r} if m in sys.modules))"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "[]"


def test_the_replay_command_is_listed_without_loading_it():
    def replay_help(parser):
        (sub,) = (a for a in parser._actions if a.dest == "command")
        return next(c.help for c in sub._choices_actions if c.dest == "replay")

    assert "meshcat" in cli.REPLAY_HELP
    assert replay_help(cli.build_parser(None)) == replay_help(cli.build_parser("replay"))
    code, out, _ = run_main(["replay", "--help"])
    assert code == 0 and "--html OUT.html" in out
    code, out, _ = run_main(["--help"])
    assert code == 0 and cli.REPLAY_HELP in out


def test_parse_override():
    assert cli.parse_override("simulation.duration=2") == ("simulation.duration", 2)
    assert cli.parse_override("metrics.healthy_window=[0.5, 1.0]")[1] == [0.5, 1.0]
    assert cli.parse_override("x.y=force_rate") == ("x.y", "force_rate")
    assert cli.parse_override('x.y="a b"') == ("x.y", "a b")
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        cli.parse_override("a..b=1")


def test_run_one_controller(tmp_path):
    path = tmp_path / "run.json"
    code, out, err = run_main(["run", CONFIG, "--controller", "bc2", "--json", str(path), *TINY])
    assert code == 0, err
    assert "Table 3. Maximum of the tracking errors [deg]" in out
    assert "cells: ours\n" in out  # not the paper's scenario: no paper column
    assert "real-time factor:" in out
    doc = json.loads(path.read_text())
    assert list(doc["controllers"]) == ["bc2"] and doc["orderings"] == []


def test_compare_output(tiny_compare):
    code, out, err, _ = tiny_compare
    assert code == 0, err
    assert "Table 6. RMSE of the tracking errors [deg]" in out
    assert "Orderings claimed by the paper" in out and "ordering checks pass" in out
    assert "ours/paper over 48 cells" in out
    assert err == ""  # no progress when stderr is not a terminal


def test_progress_bars_name_the_runs_and_the_variant(capsys):
    config = load_config(CONFIG, cli.parse_overrides(TINY[1::2]))
    cli.run_all(config, ["proposed", "bc2"], jobs=1, progress=True, label="[2/5] period 1 ms")
    err = capsys.readouterr().err
    assert "[2/5] period 1 ms: proposed, bc2 (0.3 s simulated, 1 process)" in err
    assert "2/2" in err and "bc2 done in" in err
    cli.run_all(config, ["proposed"], jobs=1, progress=False)
    assert capsys.readouterr().err == ""


def test_quiet_option_silences_progress(capsys):
    args = cli.build_parser().parse_args(["compare", CONFIG, "--quiet"])
    assert cli._shown(args) is False
    assert cli._shown(cli.build_parser().parse_args(["compare", CONFIG])) is None


@pytest.mark.parametrize("argv", [
    ["--help"],
    ["run", "paper_tables", "--controller", "bc2", *TINY],
])
def test_closed_pipe_ends_quietly(argv):
    """``hydftc ... | head``: the reader is gone before we write; no error line, no trace.

    stdout buffered, as in a shell (with PYTHONUNBUFFERED set, argparse's own write of the help
    fails first and argparse ignores it: exit code 0).
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    proc = subprocess.Popen([sys.executable, "-m", "hydftc.cli", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env={**env, "PYTHONPATH": str(REPO)})
    proc.stdout.close()  # the reader goes away at once
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == cli.EXIT_BROKEN_PIPE
    assert err == "", err


def test_configs_and_robots_are_found_by_name(tmp_path):
    code, out, err = run_main(["run", "paper_tables", "--controller", "bc2", *TINY])
    assert code == 0, err
    code, _, err = run_main(["run", "paper_table", "--controller", "bc2"])
    assert code == 2 and "'paper_table' is neither a file nor a shipped config; shipped: " in err
    assert "paper_fig, paper_sensitivity, paper_step, paper_tables" in err
    assert hydftc.load_robot("hyq_leg").joint_names == ("hip_fe", "knee_fe")


def test_compare_json_layout(tiny_compare):
    path = tiny_compare[3]
    doc = json.loads(path.read_text())
    assert set(doc) == {"config", "hydftc_version", "controllers", "orderings", "ratio_range"}
    assert doc["config"]["simulation"]["duration"] == 0.3
    assert list(doc["controllers"]) == ["proposed", "bc2", "bca"]
    for entry in doc["controllers"].values():
        for window in ("healthy", "faulty"):
            assert set(entry[window]) == {"joint1", "joint2"}
            stats = entry[window]["joint1"]
            assert set(stats) == {"max", "mean", "std", "rmse"}
            assert stats["rmse"] ** 2 == pytest.approx(stats["mean"] ** 2 + stats["std"] ** 2)
        assert set(entry["detection"]) == {"hip_cylinder", "knee_cylinder"}
        assert set(entry["transient_peak"]["knee_cylinder"]) == {"onset", "joint1", "joint2"}
        assert entry["wall_time"] > 0 and entry["real_time_factor"] > 0
    bca, bc2 = doc["controllers"]["bca"], doc["controllers"]["bc2"]
    assert bca["detection"]["hip_cylinder"]["status"] == "not_applicable"
    assert bc2["detection"]["hip_cylinder"]["status"] == "missed"
    assert bc2["identification"]["hip_cylinder"] is None
    assert bca["identification"]["hip_cylinder"]["relative"] >= 0
    assert len(doc["orderings"]) == 32
    assert set(doc["orderings"][0]) == {"claim", "measured", "passed"}
    lo, hi = doc["ratio_range"]
    assert 0 < lo <= hi
    assert [p.name for p in path.parent.iterdir()] == ["compare.json"]  # atomic, no temp files


def test_cache_shows_and_clears_the_generated_kernels(
    tmp_path, monkeypatch, leg, quiet_disturbances
):
    from hydftc.actuators import actuator_arrays
    from hydftc.compiler.cfuncs import CACHE_ENV
    from hydftc.plant import build_plant, compile_plant

    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    code, out, _ = run_main(["cache"])
    assert code == 0 and "0 generated kernels" in out
    compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg)))
    code, out, _ = run_main(["cache"])
    assert code == 0 and f"{tmp_path / 'kernels'}: 2 generated kernels" in out
    code, out, _ = run_main(["cache", "--clear"])
    assert code == 0 and out.startswith("removed ")
    assert not list((tmp_path / "kernels").glob("*.py"))


def test_non_utf8_sensitivity_file_is_one_line(tmp_path, capsys):
    path = tmp_path / "sens.toml"
    path.write_bytes(b"[[experiment]]\ntitle = \"\xe9\"\n")
    with pytest.raises(ConfigError, match=r"sens\.toml: sensitivity experiments is not UTF-8 text"):
        cli.load_experiments(str(path))


def test_run_names_the_cylinders_of_each_valve_group():
    """`hydftc run` prints a valve group with its cylinders (one pressure pair, A104)."""
    excavator = load_config(REPO / "configs" / "excavator.toml")
    assert cli.valve_groups_text(excavator).endswith(": boom_valve (boom_left, boom_right)")
    assert cli.valve_groups_text(load_config(CONFIG)) == ""  # the leg: a valve per cylinder


def test_a_bad_compile_worker_count_is_one_line(monkeypatch):
    monkeypatch.setenv("HYDFTC_COMPILE_WORKERS", "many")
    code, _, err = run_main(["run", CONFIG, "--controller", "bc2", *TINY])
    assert code == 2
    assert err.splitlines()[-1] == ("hydftc: error: environment variable HYDFTC_COMPILE_WORKERS "
                                    "= 'many' must be a whole number >= 1 (1: compile in this "
                                    "process only)")
    assert "Traceback" not in err
