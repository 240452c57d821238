"""Atomic file writes: a crash mid-write leaves no half file and never damages the target.

A write goes to a temporary file beside the destination, is fsynced and moved onto it
(`os.replace`). What the destination is decides how:

- a regular file (or a new name): replaced atomically;
- a symbolic link: the file it points to is replaced (the link stays a link), so writing
  through ``latest.json -> runs/3.json`` updates ``runs/3.json``;
- a stream, i.e. a character device (``/dev/null``, a terminal), a FIFO or one of this
  process's open files (``/dev/stdout``, ``/proc/self/fd/N``): written directly (a stream
  cannot be replaced, and has no half state to protect), by `write_atomic` only;
- anything else (a directory, a socket, a block device) is refused with an `OutputError`.

Temporary files are named ``.<name>.hydftc-<host>-<pid>-<random>.tmp``. A writer killed
mid-write (kill -9) leaves its temporary behind; the next write into the same directory removes
those of ours whose writer is gone: same host and process no longer alive, or older than
STALE_AGE whatever the host (a shared directory seen from another machine).
"""

from __future__ import annotations

import contextlib
import os
import re
import socket
import stat
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hydftc.core.errors import OutputError
from hydftc.core.workers import process_alive

FILE_MODE = 0o644  # rw-r--r--: mkstemp's 0600 would hide results from other users
STALE_AGE = 24 * 3600.0  # [s] a temporary of ours this old is stale even if its writer lives
_TAG = "hydftc"
_TEMPORARY = re.compile(rf"^\..+\.{_TAG}-(?P<host>.+)-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp$")
_PROCESS_FILES = re.compile(r"^/proc/(self|thread-self|\d+)/fd/\d+$|^/dev/fd/\d+$")
_MAX_LINKS = 40  # symbolic links followed before giving up (Linux's own limit)


def _host() -> str:
    """This machine's name as used in temporary names (no dashes, no dots)."""
    return re.sub(r"[^A-Za-z0-9_]", "_", socket.gethostname()) or "host"


def _temporary_prefix(path: Path) -> str:
    return f".{path.name}.{_TAG}-{_host()}-{os.getpid()}-"


def remove_stale_temporaries(directory: str | Path, now: float | None = None) -> list[Path]:
    """Delete our temporary files in `directory` whose writer is gone; returns those deleted.

    Only names of the form this module creates are considered (module docstring): a file of
    this host whose process is no longer alive, or of any host and older than STALE_AGE.
    """
    now = time.time() if now is None else now
    removed = []
    with contextlib.suppress(OSError), os.scandir(directory) as entries:
        for entry in entries:
            match = _TEMPORARY.match(entry.name)
            if match is None or not entry.is_file(follow_symlinks=False):
                continue
            with contextlib.suppress(OSError):
                ours = match["host"] == _host()
                if (ours and not process_alive(int(match["pid"]))) or (
                        now - entry.stat(follow_symlinks=False).st_mtime > STALE_AGE):
                    os.unlink(entry.path)
                    removed.append(Path(entry.path))
    return removed


def _is_process_file(path: Path) -> bool:
    """Whether `path`, or a link on the way to its target, is one of a process's open files."""
    for _ in range(_MAX_LINKS):
        if _PROCESS_FILES.match(str(path)):
            return True
        if not path.is_symlink():
            return False
        path = path.parent / os.readlink(path)
    return False


def destination(path: str | Path) -> tuple[Path, bool]:
    """Where a write of `path` goes and whether it is a stream (written directly).

    Returns:
        (the file to replace, False) for a regular or new file, the link's target for a
        symbolic link; (path, True) for a stream (module docstring).

    Raises:
        OutputError: `path` is a directory, a socket or a block device.
    """
    path = Path(path)
    if _is_process_file(Path(os.path.abspath(path))):
        return path, True
    target = Path(os.path.realpath(path))
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        return target, False
    except OSError as error:
        raise OutputError(f"{path}: cannot write: {error.strerror}") from None
    if stat.S_ISREG(mode):
        return target, False
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return path, True
    kind = "a directory" if stat.S_ISDIR(mode) else "a socket" if stat.S_ISSOCK(mode) else (
        "a block device" if stat.S_ISBLK(mode) else "not a regular file")
    raise OutputError(f"{path}: is {kind}; give the path of a file to write")


@contextmanager
def atomic_target(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success fsync it and move it onto `path`.

    Whatever the block writes to the temporary path appears at `path` all at once (os.replace),
    or not at all: on any exception the temporary file is removed and `path` is untouched. A
    symbolic link's target is replaced; a stream or any other non-regular destination is
    refused (`OutputError`): use `write_atomic` for streams.
    """
    target, stream = destination(path)
    if stream:
        raise OutputError(f"{path}: is a stream (device, FIFO or open file); give the path of a "
                          "regular file")
    tmp = _create_temporary(target, path)
    try:
        yield tmp
        with open(tmp, "rb+") as raw:
            os.fsync(raw.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _create_temporary(target: Path, shown: str | Path) -> Path:
    """A new, empty temporary file of ours beside `target` (stale ones of ours removed first)."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(target.parent)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=_temporary_prefix(target),
                                   suffix=".tmp")
    except OSError as error:
        raise OutputError(f"{shown}: cannot write in {target.parent}: {error.strerror}") from None
    os.close(fd)
    return Path(tmp)


def check_writable(path: str | Path, directory: bool = False) -> None:
    """Fail now, before any work, if `path` could not be written.

    Args:
        path: A file to be written (`write_atomic`), or with `directory` a directory to be
            written into (if missing, its nearest existing ancestor must be writable; nothing
            is created).
        directory: Whether `path` is a directory.

    Raises:
        OutputError: One line naming the path and the reason.
    """
    path = Path(path)
    if directory:
        if path.exists() and not path.is_dir():
            raise OutputError(f"{path}: is not a directory")
        existing = path  # the directory, or its nearest existing ancestor (nothing is created)
        while not existing.exists() and existing != existing.parent:
            existing = existing.parent
        if not existing.is_dir():
            raise OutputError(f"{path}: cannot write in {existing}: not a directory")
        _probe(existing, path)
        return
    target, stream = destination(path)
    if not stream:
        check_writable(target.parent, directory=True)


def _probe(directory: Path, shown: Path) -> None:
    """Create and remove a temporary file of ours in `directory` (stale ones removed first)."""
    try:
        remove_stale_temporaries(directory)
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=_temporary_prefix(directory / "probe"),
                                   suffix=".tmp")
    except OSError as error:
        raise OutputError(f"{shown}: cannot write in {directory}: {error.strerror}") from None
    os.close(fd)
    os.unlink(tmp)


def write_atomic(path: str | Path, text: str) -> Path:
    """Write `text` (UTF-8) to `path` atomically (a stream: directly); returns the path."""
    if not isinstance(text, str):
        raise TypeError(f"write_atomic needs a str, not {type(text).__name__}")
    target, stream = destination(path)
    if stream:
        try:
            with open(target, "a", encoding="utf-8") as out:
                out.write(text)
        except OSError as error:
            raise OutputError(f"{path}: cannot write: {error.strerror}") from None
        return Path(path)
    with atomic_target(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_figure_atomic(figure, path: str | Path, dpi: int) -> Path:
    """Save a matplotlib figure to `path` atomically, in the format its suffix names."""
    path = Path(path)
    with atomic_target(path) as tmp:
        figure.savefig(tmp, dpi=dpi, format=path.suffix.lstrip("."))
    return path
