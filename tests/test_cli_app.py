"""The hydftc console script (hydftc.cli.app): help, start-up, error paths, closed pipes."""

import os
import subprocess
import sys

import pytest
from command_line import CONFIG, REPO, TINY, assert_one_line_error, run_main

from hydftc import cli
from hydftc.cli import exits
from hydftc.cli.app import REPLAY_HELP, build_parser, command_word, entry_point, main
from hydftc.core.errors import SimulationError
from hydftc.studies import comparison


def test_the_package_exports_only_the_entry_points():
    """`hydftc.cli.main` is the function; the parser lives in `hydftc.cli.app`."""
    assert cli.__all__ == ["entry_point", "main"]
    assert cli.main is main and cli.entry_point is entry_point


@pytest.mark.parametrize("command", [[], ["run"], ["compare"], ["reproduce"]])
def test_help(command):
    code, out, _ = run_main([*command, "--help"])
    assert code == 0
    assert "usage: hydftc" in out


def test_help_lists_every_command():
    code, out, _ = run_main(["--help"])
    assert code == 0
    for command in ("run", "compare", "plot", "figures", "reproduce", "sweep", "report", "cache",
                    "replay", "calibrate", "convergence"):
        assert f"\n    {command}" in out, command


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


def test_simulation_error_exits_1(monkeypatch):
    def diverge(config, controller, backend):
        raise SimulationError(f"{controller}: pressure P1 of hip_cylinder left [Pr, Ps]")

    monkeypatch.setattr(comparison, "run_scenario", diverge)
    code, out, err = run_main(["compare", CONFIG, "--jobs", "1", *TINY])
    assert code == exits.EXIT_FAILURE
    assert err.splitlines()[-1] == (
        "hydftc: error: proposed: pressure P1 of hip_cylinder left [Pr, Ps]")
    assert "Traceback" not in err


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

    assert "meshcat" in REPLAY_HELP
    assert replay_help(build_parser(None)) == replay_help(build_parser("replay"))
    code, out, _ = run_main(["replay", "--help"])
    assert code == 0 and "--html OUT.html" in out
    code, out, _ = run_main(["--help"])
    assert code == 0 and REPLAY_HELP in out


def test_command_word_is_the_first_word_that_is_not_an_option():
    assert command_word(["--quiet", "compare", CONFIG]) == "compare"
    assert command_word(["--help"]) is None
    assert command_word(None) is None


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
    assert proc.wait(timeout=300) == exits.EXIT_BROKEN_PIPE
    assert err == "", err


def test_a_bad_compile_worker_count_is_one_line(monkeypatch):
    monkeypatch.setenv("HYDFTC_COMPILE_WORKERS", "many")
    code, _, err = run_main(["run", CONFIG, "--controller", "bc2", *TINY])
    assert code == 2
    assert err.splitlines()[-1] == ("hydftc: error: environment variable HYDFTC_COMPILE_WORKERS "
                                    "= 'many' must be a whole number >= 1 (1: compile in this "
                                    "process only)")
    assert "Traceback" not in err
