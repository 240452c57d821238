"""hydftc.compiler.parallel: a cold compilation's parts in worker processes, loaded afterwards."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba import typeof, types

from hydftc.compiler import parallel
from hydftc.compiler.handles import HandleType, by_handle
from hydftc.compiler.jit import compiled
from hydftc.core.errors import ConfigError
from hydftc.scenario.reference import sinusoid

REPO = Path(__file__).resolve().parent.parent


def test_a_named_tuple_is_typed_as_the_handle_the_loops_receive():
    reference = sinusoid(*(np.zeros(2) for _ in range(4)))
    expected = HandleType(typeof(reference))
    assert parallel.numba_type(reference) == expected
    assert parallel.numba_type(by_handle(reference)) == expected
    assert parallel.numba_type(np.zeros(3)) == types.float64[::1]
    assert parallel.numba_type(0) == types.int64 and parallel.numba_type(0.0) == types.float64


@pytest.mark.parametrize("text", ["0", "-1", "two", "1.5", ""])
def test_a_bad_worker_count_names_the_variable(monkeypatch, text):
    monkeypatch.setenv(parallel.WORKERS_VARIABLE, text)
    with pytest.raises(ConfigError, match=f"HYDFTC_COMPILE_WORKERS = '{text}' must be a whole"):
        parallel.worker_count()


def test_a_bad_worker_count_is_refused_on_a_warm_cache_too(monkeypatch):
    from hydftc.actuators import hydraulics as h

    h.smooth_sign(0.5)  # compiled (or loaded) here: nothing left to compile
    monkeypatch.setenv(parallel.WORKERS_VARIABLE, "many")
    with pytest.raises(ConfigError, match="HYDFTC_COMPILE_WORKERS = 'many'"):
        parallel.compile_side_by_side(h.smooth_sign, (0.5,), [])


def test_worker_count_defaults_to_the_cores_this_process_may_use(monkeypatch):
    monkeypatch.delenv(parallel.WORKERS_VARIABLE, raising=False)
    assert parallel.worker_count() == len(os.sched_getaffinity(0))
    monkeypatch.setenv(parallel.WORKERS_VARIABLE, "3")
    assert parallel.worker_count() == 3


def test_jobs_are_dealt_to_processes_in_turn():
    calls = [[parallel.Call(f"f{i}", ())] for i in range(5)]
    shares = parallel._split(calls, 2)
    assert [[c.function for c in share] for share in shares] == [["f0", "f2", "f4"],
                                                                 ["f1", "f3"]]
    assert len(parallel._split(calls[:1], 4)) == 1  # never more processes than jobs


def test_a_local_function_cannot_be_sent_to_a_worker():
    @compiled
    def local(x):
        return x

    with pytest.raises(TypeError, match="local is not importable"):
        parallel._job_payload([parallel.Call(local, (1.0,))])


SIDE_BY_SIDE = """
import json, warnings
from hydftc.actuators import hydraulics as h
from hydftc.compiler.parallel import Call, compile_side_by_side
jobs = [[Call(h.smooth_sign, (0.5,))], [Call(h.signed_root, (1.0, 2.0)), Call(h.smooth_friction,
        (0.1, 1.0, 2.0, 3.0))], [Call(h.leakage_flow, {bad})]]
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    workers = compile_side_by_side(h.chamber_volumes, (0.1, 0.2, 0.3, 0.4, 0.5), jobs)
    h.signed_root(1.0, 2.0), h.smooth_friction(0.1, 1.0, 2.0, 3.0), h.smooth_sign(0.5)
    again = compile_side_by_side(h.smooth_sign, (0.5,), jobs)
print(json.dumps({{"workers": workers, "again": again, "warnings": [str(w.message) for w in caught],
    "loaded": [sum(f.stats.cache_hits.values()) for f in (h.signed_root, h.smooth_friction)],
    "compiled_here": sum(h.smooth_sign.stats.cache_misses.values())}}))
"""


def _side_by_side(tmp_path: Path, bad: str) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
           parallel.WORKERS_VARIABLE: "3", "PYTHONPATH": str(REPO)}
    done = subprocess.run([sys.executable, "-c", SIDE_BY_SIDE.format(bad=bad)],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_parts_compiled_by_workers_are_loaded_from_the_cache(tmp_path):
    """Two workers fill numba's cache (one fails); this process compiles its own job only."""
    outcome = _side_by_side(tmp_path, bad="('not a float',)")
    assert outcome["workers"] == 2
    assert outcome["loaded"] == [1, 1]  # the worker's job: loaded, not compiled
    assert outcome["compiled_here"] == 1  # the first job, in this process
    assert outcome["again"] == 0  # compiled already: nothing to do
    assert len(outcome["warnings"]) == 1
    assert "a compile worker failed" in outcome["warnings"][0]
    assert "this process compiles its part" in outcome["warnings"][0]


def _never_cached_loop():
    import numba

    @numba.njit
    def loop(x):
        return x

    return loop


def _uncompiled_loop() -> tuple:
    """A disk-cached dispatcher and arguments it has never been compiled for (nor will be)."""
    from hydftc.actuators import hydraulics as h

    return h.chamber_volumes, ("never compiled for a string",)


def test_a_loop_without_a_disk_cache_is_compiled_here_alone(monkeypatch):
    from hydftc.actuators import hydraulics as h

    monkeypatch.setenv(parallel.WORKERS_VARIABLE, "2")
    monkeypatch.setattr(parallel.subprocess, "Popen", None)  # would fail if a worker started
    loop = _never_cached_loop()  # numba.njit without cache=True
    assert not parallel.has_disk_cache(loop) and parallel.has_disk_cache(h.smooth_sign)
    jobs = [[parallel.Call(h.smooth_sign, (0.5,))], [parallel.Call(h.signed_root, (1.0, 2.0))]]
    assert parallel.compile_side_by_side(loop, (1.0,), jobs) == 0


def test_a_worker_that_cannot_start_leaves_its_part_to_this_process(monkeypatch):
    from hydftc.actuators import hydraulics as h

    def refuse(*args, **kwargs):
        raise OSError("no processes here")

    monkeypatch.setenv(parallel.WORKERS_VARIABLE, "2")
    monkeypatch.setattr(parallel.subprocess, "Popen", refuse)
    jobs = [[parallel.Call(h.smooth_sign, (0.5,))], [parallel.Call(h.signed_root, (1.0, 2.0))]]
    with pytest.warns(RuntimeWarning, match=r"no compile worker could be started \(no proc"):
        assert parallel.compile_side_by_side(*_uncompiled_loop(), jobs) == 0
    assert (types.float64,) in h.smooth_sign.overloads  # this process's own job was compiled


class _Failing:
    """Stands for a dispatcher whose compilation is interrupted."""

    def compile(self, signature):
        raise KeyboardInterrupt


def test_an_interrupted_compilation_leaves_no_worker_running(monkeypatch):
    from hydftc.actuators import hydraulics as h

    started = []
    popen = subprocess.Popen

    def record(*args, **kwargs):
        started.append(popen(*args, **kwargs))
        return started[-1]

    monkeypatch.setenv(parallel.WORKERS_VARIABLE, "2")
    monkeypatch.setattr(parallel.subprocess, "Popen", record)
    jobs = [[parallel.Call(_Failing(), ())], [parallel.Call(h.signed_root, (1.0, 2.0))]]
    with pytest.raises(KeyboardInterrupt):
        parallel.compile_side_by_side(*_uncompiled_loop(), jobs)
    assert len(started) == 1 and started[0].returncode is not None  # killed and reaped
