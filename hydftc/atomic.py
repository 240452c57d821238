"""Atomic file writes: a crash mid-write leaves no half file and never damages the target."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

FILE_MODE = 0o644  # rw-r--r--: mkstemp's 0600 would hide results from other users


@contextmanager
def atomic_target(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success fsync it and move it onto `path`.

    Whatever the block writes to the temporary path appears at `path` all at once (os.replace),
    or not at all: on any exception the temporary file is removed and `path` is untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as raw:
            os.fsync(raw.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, text: str) -> Path:
    """Write `text` (UTF-8) to `path` atomically; returns the path."""
    with atomic_target(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_figure_atomic(figure, path: str | Path, dpi: int) -> Path:
    """Save a matplotlib figure to `path` atomically, in the format its suffix names."""
    path = Path(path)
    with atomic_target(path) as tmp:
        figure.savefig(tmp, dpi=dpi, format=path.suffix.lstrip("."))
    return path
