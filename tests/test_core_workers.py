"""Worker processes end when the process that started them is killed with SIGKILL."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from hydftc.core.workers import EXIT_PARENT_DIED, process_alive

WAIT = 10.0  # [s] how long the workers may take to go

FAKE_RUN = '''
import os, sys, time
def fake_run(*args, **kwargs):  # stands for a long simulation
    sys.stdout.write(f"{os.getpid()}\\n")  # one write: print's two would interleave across workers
    sys.stdout.flush()
    time.sleep(120)
'''

PARENTS = {
    # `compare`: comparison.run_all's pool, its worker function replaced before the workers fork
    "compare": FAKE_RUN + '''
from hydftc.studies import comparison
fake_run.__module__, fake_run.__qualname__ = "hydftc.studies.comparison", "_worker"
comparison._worker = fake_run
comparison.build_scenario = comparison.compile_once = lambda *args: None  # nothing to compile
comparison.run_all({"simulation": {"duration": 1.0}}, ["a", "b"], jobs=2, progress=False)
''',
    # `sweep`: its local engine, with the SIGTERM handler run_sweep installs (inherited by the
    # forked workers: why a SIGTERM parent-death signal did not stop them)
    "sweep": FAKE_RUN + '''
import signal
from hydftc.studies.sweep.execute import _LocalPool, _raise_interrupt
signal.signal(signal.SIGTERM, _raise_interrupt)
engine = _LocalPool(2)
futures = [engine.pool.submit(fake_run) for _ in range(2)]
time.sleep(120)
''',
}


def gone_within(pids, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not any(process_alive(pid) for pid in pids):
            return True
        time.sleep(0.1)
    return False


@pytest.mark.parametrize("command", sorted(PARENTS))
def test_workers_end_when_their_parent_is_killed(command):
    parent = subprocess.Popen([sys.executable, "-c", PARENTS[command]], stdout=subprocess.PIPE,
                              text=True)
    try:
        workers = [int(parent.stdout.readline()) for _ in range(2)]  # both are running a task
        assert len(set(workers)) == 2 and all(process_alive(pid) for pid in workers)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=WAIT)
        assert gone_within(workers, WAIT), f"workers {workers} outlived their parent"
    finally:
        parent.kill()
        parent.wait(timeout=WAIT)


def test_watcher_ends_a_process_whose_starter_is_not_its_parent():
    # The parent-death signal covers direct children only; the watcher thread covers the rest.
    starter = subprocess.Popen(["sleep", "120"])
    code = textwrap.dedent(f"""
        import time
        from hydftc.core.workers import die_with_parent
        die_with_parent({starter.pid})
        print("watching", flush=True)
        time.sleep(120)
    """)
    watched = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert watched.stdout.readline() == "watching\n"
        start = time.monotonic()
        starter.kill()
        assert watched.wait(timeout=WAIT) == EXIT_PARENT_DIED
        assert time.monotonic() - start < 2.0
    finally:
        for process in (starter, watched):
            process.kill()
            process.wait(timeout=WAIT)


def test_a_process_that_is_already_gone_ends_the_worker_at_once():
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    dead = int(done.stdout)
    code = f"from hydftc.core.workers import die_with_parent; die_with_parent({dead}); print('x')"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=False)
    assert (run.returncode, run.stdout) == (EXIT_PARENT_DIED, "")
    assert process_alive(os.getpid())
