"""The console script's outputs: checked before any simulation; end stops on the command line."""

import pytest
from short_scenarios import PAPER_FIG
from test_cli import CONFIG, TINY, assert_one_line_error, run_main

from hydftc import cli

LIMIT = [  # a broken differentiator drives the knee onto its end stop at 1.35 s
    "--set", "controller.rate_differentiator.lipschitz=1e30",
    "--set", "simulation.duration=1.5",
    "--set", "metrics.healthy_window=[0.5, 1.0]",
    "--set", "metrics.faulty_window=[1.0, 1.5]",
]


@pytest.fixture
def no_simulation(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("simulated before checking the outputs")

    monkeypatch.setattr(cli, "run_all", refuse)
    monkeypatch.setattr(cli, "run_controller", refuse)


@pytest.mark.parametrize(("argv", "match"), [
    (["compare", CONFIG, "--out", "{file}/records"], "records: cannot write in"),
    (["run", CONFIG, "--controller", "bc2", "--out", "{file}"], "file: is not a directory"),
    (["run", CONFIG, "--controller", "bc2", "--json", "{dir}"], "is a directory; give the path"),
    (["compare", CONFIG, "--json", "{file}/x.json"], "x.json: cannot write: Not a directory"),
    (["figures", CONFIG, "--out", "{file}"], "file: is not a directory"),
    (["reproduce", CONFIG, "--out", "{dir}"], "is a directory; give the path"),
])
def test_unwritable_outputs_fail_before_the_simulation(tmp_path, no_simulation, argv, match):
    (tmp_path / "file").write_text("")
    (tmp_path / "dir").mkdir()
    argv = [a.format(file=tmp_path / "file", dir=tmp_path / "dir") for a in argv]
    assert_one_line_error(*run_main([*argv, *TINY]), 2, match)


def test_stream_outputs_are_accepted():
    cli.check_outputs(files=["/dev/null", "/dev/stdout"])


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
