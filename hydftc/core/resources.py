"""Robots and configs shipped with hydftc, found by name: ``load_robot("hyq_leg")``.

Where they are:

* installed from a wheel: package data, ``hydftc/data/robots/*.urdf`` and
  ``hydftc/data/configs/*.toml`` (pyproject.toml maps the repository's ``robots/`` and
  ``configs/`` folders there, so a config's ``../robots/hyq_leg.urdf`` still resolves);
* in a source checkout (``PYTHONPATH`` or an editable install): the repository's ``robots/``
  and ``configs/`` folders beside the ``hydftc`` package.

A name is a file stem without a folder or suffix (``paper_tables``, ``hyq_leg``); anything
else, or a name that is an existing file, is taken as a path, so files are still accepted.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from hydftc.core.errors import HydftcError


class Kind(NamedTuple):
    """One kind of shipped file: its folder and suffix."""

    folder: str
    suffix: str


ROBOTS = Kind("robots", ".urdf")
CONFIGS = Kind("configs", ".toml")
_PACKAGE = Path(__file__).resolve().parents[1]  # hydftc/


def data_directory(kind: Kind) -> Path:
    """The folder holding the shipped files of `kind` (package data, else the checkout's)."""
    installed = _PACKAGE / "data" / kind.folder
    return installed if installed.is_dir() else _PACKAGE.parent / kind.folder


def shipped(kind: Kind) -> list[str]:
    """Names of the shipped files of `kind`, sorted."""
    folder = data_directory(kind)
    return sorted(p.stem for p in folder.glob(f"*{kind.suffix}")) if folder.is_dir() else []


def is_name(text: str | Path) -> bool:
    """Whether `text` is a bare name (no folder, no suffix) rather than a path."""
    path = Path(text)
    return len(path.parts) == 1 and not path.suffix and not path.exists()


def resolve(kind: Kind, text: str | Path, error: type[HydftcError]) -> Path:
    """The file `text` names: a shipped file for a bare name, else `text` as a path.

    Raises:
        error: A bare name that is not shipped; the message lists the shipped names.
    """
    if not is_name(text):
        return Path(text)
    candidate = data_directory(kind) / f"{text}{kind.suffix}"
    if candidate.is_file():
        return candidate
    raise error(f"{text!r} is neither a file nor a shipped {kind.folder[:-1]}; shipped: "
                f"{', '.join(shipped(kind)) or 'none'} (or give a path to a "
                f"{kind.suffix} file)")
