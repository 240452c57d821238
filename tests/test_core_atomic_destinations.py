"""Atomic writes through links, to streams, refusals, stale temporaries and writability."""

import os
import socket
import subprocess
import sys
import threading
import time

import pytest

from hydftc.core.atomic import (
    STALE_AGE,
    atomic_target,
    check_writable,
    remove_stale_temporaries,
    write_atomic,
)
from hydftc.core.errors import HydftcError, OutputError


def names(directory):
    return sorted(p.name for p in directory.iterdir())


def test_symlink_is_written_through_to_its_target(tmp_path):
    (tmp_path / "runs").mkdir()
    target = tmp_path / "runs" / "3.json"
    target.write_text("old\n")
    link = tmp_path / "latest.json"
    link.symlink_to("runs/3.json")
    write_atomic(link, "new\n")
    assert link.is_symlink() and os.readlink(link) == "runs/3.json"
    assert target.read_text() == "new\n"
    assert names(tmp_path / "runs") == ["3.json"] and names(tmp_path) == ["latest.json", "runs"]


def test_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "out.json"
    link.symlink_to(tmp_path / "made" / "here.json")
    write_atomic(link, "x\n")
    assert link.is_symlink() and (tmp_path / "made" / "here.json").read_text() == "x\n"


def test_character_devices_are_written_directly():
    assert write_atomic("/dev/null", "nothing\n").name == "null"
    assert os.path.exists("/dev/null") and not os.path.isfile("/dev/null")
    with pytest.raises(OutputError, match=r"^/dev/full: cannot write: No space left on device$"):
        write_atomic("/dev/full", "x" * 100_000)


def test_fifo_is_written_directly_and_stays_a_fifo(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()))
    reader.start()
    write_atomic(fifo, "through the pipe\n")
    reader.join(timeout=10)
    assert received == ["through the pipe\n"]
    assert fifo.is_fifo() and names(tmp_path) == ["pipe"]


def test_stdout_of_the_process_is_a_stream(tmp_path):
    out = tmp_path / "captured.txt"
    code = "from hydftc.core.atomic import write_atomic; print('first', flush=True); " \
           "write_atomic('/dev/stdout', 'second\\n')"
    with open(out, "w") as handle:  # stdout redirected to a regular file: appended, not replaced
        subprocess.run([sys.executable, "-c", code], stdout=handle, check=True, timeout=60)
    assert out.read_text() == "first\nsecond\n"
    assert names(tmp_path) == ["captured.txt"]


def test_non_regular_destinations_are_refused(tmp_path):
    (tmp_path / "out").mkdir()
    with pytest.raises(OutputError, match=r"out: is a directory; give the path of a file"):
        write_atomic(tmp_path / "out", "x")
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp_path / "sock"))
    try:
        with pytest.raises(OutputError, match=r"sock: is a socket"):
            write_atomic(tmp_path / "sock", "x")
    finally:
        sock.close()
    with pytest.raises(OutputError, match=r"^/dev/null: is a stream"), atomic_target("/dev/null"):
        pass
    assert isinstance(OutputError("x"), HydftcError)


def temporary_name(destination, host, pid):
    return f".{destination}.hydftc-{host}-{pid}-abc123_x.tmp"


def dead_pid():
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    return int(done.stdout)


def test_only_our_stale_temporaries_are_removed(tmp_path):
    from hydftc.core.atomic import _host

    host = _host()
    dead = tmp_path / temporary_name("a.json", host, dead_pid())
    alive = tmp_path / temporary_name("b.json", host, os.getpid())
    remote = tmp_path / temporary_name("c.json", "elsewhere", 1)
    remote_old = tmp_path / temporary_name("d.json", "elsewhere", 1)
    foreign = tmp_path / ".e.json.k3j4h5.tmp"  # not our naming: never touched
    for path in (dead, alive, remote, remote_old, foreign):
        path.write_text("half")
    old = time.time() - STALE_AGE - 10.0
    os.utime(remote_old, (old, old))
    assert sorted(remove_stale_temporaries(tmp_path)) == sorted([dead, remote_old])
    assert names(tmp_path) == sorted(p.name for p in (alive, remote, foreign))


def test_a_reused_pid_keeps_a_temporary_until_it_is_stale(tmp_path):
    """A dead writer's PID taken by a live process: its file stays, at most STALE_AGE."""
    from hydftc.core.atomic import _host

    reused = tmp_path / temporary_name("a.json", _host(), os.getpid())  # a live process
    reused.write_text("half")
    assert remove_stale_temporaries(tmp_path) == [] and reused.exists()
    old = time.time() - STALE_AGE - 10.0
    os.utime(reused, (old, old))
    assert remove_stale_temporaries(tmp_path) == [reused] and names(tmp_path) == []


def test_a_killed_writer_leaves_a_temporary_the_next_write_removes(tmp_path):
    target = tmp_path / "results.json"
    code = ("import sys, time; from hydftc.core.atomic import atomic_target\n"
            f"with atomic_target({str(target)!r}) as tmp:\n"
            "    tmp.write_text('half'); print('ready', flush=True); time.sleep(60)\n")
    writer = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert writer.stdout.readline() == "ready\n"
    writer.kill()  # SIGKILL: no cleanup runs
    writer.wait(timeout=10)
    (left,) = names(tmp_path)
    assert left.startswith(".results.json.hydftc-") and left.endswith(".tmp")
    write_atomic(target, "whole\n")
    assert names(tmp_path) == ["results.json"] and target.read_text() == "whole\n"


def test_writability_is_checked_before_any_work(tmp_path):
    check_writable(tmp_path / "new" / "dir", directory=True)
    check_writable(tmp_path / "new" / "file.json")
    assert names(tmp_path) == []  # nothing created, no probe left
    (tmp_path / "plain").write_text("")
    with pytest.raises(OutputError, match=r"plain: is not a directory"):
        check_writable(tmp_path / "plain", directory=True)
    with pytest.raises(OutputError, match=r"plain/sub: cannot write in .*plain: not a directory$"):
        check_writable(tmp_path / "plain" / "sub", directory=True)  # its parent is a file
    with pytest.raises(OutputError, match=r"plain/x\.json: cannot write: Not a directory$"):
        check_writable(tmp_path / "plain" / "x.json")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    if os.access(locked, os.W_OK):  # root ignores the mode
        pytest.skip("running as root: permissions are not enforced")
    with pytest.raises(OutputError, match=r"locked.*cannot write in .*Permission denied"):
        check_writable(locked, directory=True)
