"""The console script's outputs: checked before any simulation, no temporary left behind after a
killed run; end stops on the command line."""

import os
import signal
import subprocess
import sys

import pytest
from short_scenarios import PAPER_FIG
from test_cli import CONFIG, TINY, assert_one_line_error, run_main

from hydftc import cli
from hydftc.core.atomic import _host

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


# A compare that blocks inside its first record's write, its temporary file half written.
_BLOCKED_COMPARE = """
import sys, time
import hydftc.results.record
from hydftc import cli

original, written = hydftc.results.record._write_dataset, []

def blocking(group, name, data, attrs):
    original(group, name, data, attrs)
    written.append(name)
    if len(written) == 3:
        group.file.flush()
        print("ready", flush=True)
        time.sleep(120)

hydftc.results.record._write_dataset = blocking
cli.main(sys.argv[1:])
"""


def test_compare_after_a_killed_compare_leaves_no_temporary(tmp_path):
    """kill -9 mid-write leaves a temporary; the next compare into DIR removes it, and only it."""
    out = tmp_path / "records"
    args = ["compare", CONFIG, "--jobs", "1", "--quiet", "--out", str(out), *TINY]
    writer = subprocess.Popen([sys.executable, "-c", _BLOCKED_COMPARE, *args],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert writer.stdout.readline() == "ready\n"
    finally:
        os.kill(writer.pid, signal.SIGKILL)  # no cleanup runs
        writer.wait(timeout=30)
    (stale,) = os.listdir(out)
    assert stale.startswith(f".proposed.h5.hydftc-{_host()}-{writer.pid}-")
    assert stale.endswith(".tmp") and (out / stale).stat().st_size > 0
    kept = [f".bc2.h5.hydftc-{_host()}-{os.getpid()}-live_1.tmp",  # a live writer's
            f".bca.h5.hydftc-elsewhere-{writer.pid}-remote_1.tmp",  # another machine's
            ".proposed.h5.x7y8z9.tmp", "notes.tmp"]  # not ours
    for name in kept:
        (out / name).write_text("someone else's")
    code, _, err = run_main(args)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(["bc2.h5", "bca.h5", "proposed.h5", *kept])
