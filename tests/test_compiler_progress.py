"""hydftc.compiler.progress: the compile notice and bars; compile once before worker processes."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hydftc.compiler.progress as progress

REPO = Path(__file__).resolve().parent.parent


def test_the_notice_expects_a_shorter_compile_with_compile_workers(monkeypatch):
    monkeypatch.setenv("HYDFTC_COMPILE_WORKERS", "1")
    alone = progress.first_compile_seconds()
    monkeypatch.setenv("HYDFTC_COMPILE_WORKERS", "2")
    assert progress.first_compile_seconds() < alone


def test_compile_notice_only_when_the_warm_up_takes_long(capsys):
    with progress.compile_notice("hyq_leg", True, delay=0.05):
        time.sleep(0.3)
    err = capsys.readouterr().err
    assert ("hydftc: compiling kernels for hyq_leg (first run on this machine, about "
            f"{progress.first_compile_seconds()} s; cached afterwards)") in err
    assert "hydftc: compiled in 0 s" in err
    with progress.compile_notice("hyq_leg", True, delay=0.5):
        pass  # a warm cache: nothing to say
    with progress.compile_notice("hyq_leg", False, delay=0.0):
        time.sleep(0.1)  # --quiet
    assert capsys.readouterr().err == ""


def test_bars_are_quiet_off_a_terminal(capsys):
    assert not progress.interactive()  # pytest's captured stderr is no terminal
    with progress.bar(3, "runs") as shown:
        shown.update(3)
    assert capsys.readouterr().err == ""
    with progress.bar(3, "runs", enabled=True) as shown:
        shown.update(3)
    assert "runs" in capsys.readouterr().err


def test_a_notebook_widget_gets_its_description_escaped(monkeypatch):
    import types

    seen = {}

    class Widget:  # stands in for tqdm.notebook.tqdm, which renders desc as HTML
        def __init__(self, **kwargs):
            seen.update(kwargs)

    Widget.__module__ = "tqdm.notebook"
    monkeypatch.setitem(sys.modules, "tqdm.auto", types.SimpleNamespace(tqdm=Widget))
    progress.bar(1, "<b>x</b> on leg", notebook=True)
    assert seen["desc"] == "&lt;b&gt;x&lt;/b&gt; on leg"
    monkeypatch.setitem(sys.modules, "tqdm.auto", types.SimpleNamespace(tqdm=dict))
    assert progress.bar(1, "<b>x</b>", notebook=True)["desc"] == "<b>x</b>"  # a text bar


def test_simulate_progress_option(capsys):
    from short_scenarios import PAPER_FIG, SHORT_FIG

    from hydftc import build_scenario, load_config, simulate

    scenario = build_scenario(load_config(PAPER_FIG, SHORT_FIG))
    quiet = simulate(scenario, "proposed")
    assert capsys.readouterr().err == ""
    shown = simulate(scenario, "proposed", progress=True)
    err = capsys.readouterr().err
    assert "proposed on hyq_leg" in err and "real-time factor" in err
    assert (shown.trace.error == quiet.trace.error).all()  # the option changes no number


COMPILE_ONCE = """
import json, sys
from tqdm import tqdm
from hydftc import load_config
from hydftc.studies.comparison import run_outcomes
config = load_config("paper_tables", {"simulation.duration": 0.05,
                     "metrics.healthy_window": [0.0, 0.02], "metrics.faulty_window": [0.02, 0.05]})
outcomes = run_outcomes(config, ["proposed", "bc2"], "compiled", 2, None, tqdm(disable=True))
from hydftc.simulation import closed_loop as cl
parts = {f.py_func.__name__: [sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values())]
         for f in (cl.close_sample, cl.run_compiled)}
print(json.dumps({"compiled": {name: o.compiled for name, o in outcomes.items()}, "parts": parts}))
"""


@pytest.mark.slow
def test_workers_do_not_compile_what_the_parent_compiled(tmp_path):
    """With empty caches (a new machine), the parent compiles once; both workers load.

    The parent's compilation is shared with a compile worker (`compile_side_by_side`): the
    loop loads the plant's sample that the worker compiled, which fails if `compile_jobs`
    typed it otherwise than the loop calls it.
    """
    env = {**os.environ, "PYTHONPATH": str(REPO), "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
           "HYDFTC_CACHE_DIR": str(tmp_path / "hydftc"), "HYDFTC_COMPILE_WORKERS": "2"}
    done = subprocess.run([sys.executable, "-c", COMPILE_ONCE], capture_output=True, text=True,
                          env=env, timeout=1800)
    assert done.returncode == 0, done.stderr[-3000:]
    outcome = json.loads(done.stdout.strip().splitlines()[-1])
    assert outcome["compiled"] == {"proposed": False, "bc2": False}
    assert outcome["parts"] == {"close_sample": [1, 0], "run_compiled": [0, 1]}
    assert any((tmp_path / "numba").rglob("*.nbi"))  # the parent's compilation was cached
