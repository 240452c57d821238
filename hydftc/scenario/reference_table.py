"""Tabulated joint trajectories read from CSV, Parquet or HDF5: time plus one column per joint.

The file's format is its suffix: ``.csv`` (a header row of column names), ``.parquet``
(pandas with pyarrow, the ``dist`` extra) or ``.h5`` / ``.hdf5`` (one 1-D dataset per column at
the file's root: ``time`` and each joint name). Columns are found by joint name; columns of
other names are ignored. Units: seconds, and rad (revolute) or m (prismatic).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hydftc.core.errors import ConfigError

#: Suffix -> format.
FORMATS = {".csv": "csv", ".parquet": "parquet", ".h5": "hdf5", ".hdf5": "hdf5"}


def _columns_csv(path: Path) -> dict[str, np.ndarray]:
    import pandas as pd  # lazy: only tables need it

    frame = pd.read_csv(path)
    return {str(name): frame[name].to_numpy() for name in frame.columns}


def _columns_parquet(path: Path) -> dict[str, np.ndarray]:
    import pandas as pd

    frame = pd.read_parquet(path)
    return {str(name): frame[name].to_numpy() for name in frame.columns}


def _columns_hdf5(path: Path) -> dict[str, np.ndarray]:
    import h5py

    with h5py.File(path, "r") as f:
        return {name: np.asarray(f[name]) for name in f if isinstance(f[name], h5py.Dataset)}


READERS = {"csv": _columns_csv, "parquet": _columns_parquet, "hdf5": _columns_hdf5}


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """Every column of the table file, by name.

    Raises:
        ConfigError: One line naming the file: an unknown suffix, or the file cannot be read.
    """
    kind = FORMATS.get(path.suffix.lower())
    if kind is None:
        raise ConfigError(f"{path}: unknown table format {path.suffix!r}; allowed suffixes: "
                          f"{', '.join(FORMATS)}")
    if not path.is_file():
        raise ConfigError(f"{path}: no such table file (a {kind} file with a time column and "
                          "one column per joint)")
    try:
        return READERS[kind](path)
    except ImportError as err:
        raise ConfigError(f"{path}: cannot read {kind} ({err}); install hydftc[dist] for "
                          "Parquet") from None
    except Exception as err:  # noqa: BLE001 (every reader's own error is one line here)
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise ConfigError(f"{path}: cannot read as {kind}: {reason}") from None


def _numeric(path: Path, name: str, column: Any) -> np.ndarray:
    try:
        values = np.asarray(column, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{path}: column {name!r} is not numeric") from None
    if values.ndim != 1:
        raise ConfigError(f"{path}: column {name!r} has shape {values.shape}; a column is 1-D")
    return values


def read_table(path: str | Path, joint_names: Sequence[str],
               time_column: str = "time") -> tuple[np.ndarray, np.ndarray]:
    """(times (k,) [s], positions (k, n) [rad or m]) of a table file, joints in q order.

    Raises:
        ConfigError: One line naming the file: unreadable, a missing time or joint column
            (listing the columns it has), a non-numeric column.
    """
    path = Path(path)
    columns = read_columns(path)
    missing = [name for name in (time_column, *joint_names) if name not in columns]
    if missing:
        raise ConfigError(
            f"{path}: no column {missing[0]!r}; a reference table needs {time_column!r} and "
            f"one column per joint ({', '.join(joint_names)}); it has {', '.join(columns)}")
    times = _numeric(path, time_column, columns[time_column])
    positions = np.stack([_numeric(path, name, columns[name]) for name in joint_names], axis=1)
    return times, positions
