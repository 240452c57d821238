"""Tabulated joint trajectories (`hydftc.scenario.reference_table`)."""

import h5py
import numpy as np
import pandas as pd
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario.reference_table import read_table

JOINTS = ("hip", "knee")
TIME = np.linspace(0.0, 2.0, 21)  # [s]
HIP, KNEE = 0.1 * np.sin(TIME), 1.0 + 0.2 * TIME  # [rad]


def _write(path, columns):
    if path.suffix == ".csv":
        pd.DataFrame(columns).to_csv(path, index=False)
    elif path.suffix == ".parquet":
        pytest.importorskip("pyarrow")
        pd.DataFrame(columns).to_parquet(path)
    else:
        with h5py.File(path, "w") as f:
            for name, values in columns.items():
                f[name] = values
    return path


@pytest.mark.parametrize("suffix", [".csv", ".parquet", ".h5"])
def test_columns_are_found_by_joint_name(tmp_path, suffix):
    path = _write(tmp_path / f"ref{suffix}", {"knee": KNEE, "time": TIME, "other": TIME,
                                              "hip": HIP})
    times, positions = read_table(path, JOINTS)
    np.testing.assert_allclose(times, TIME, rtol=1e-15)
    np.testing.assert_allclose(positions, np.stack([HIP, KNEE], axis=1), rtol=1e-15)


def test_a_missing_joint_column_names_the_file_and_the_columns(tmp_path):
    path = _write(tmp_path / "ref.csv", {"time": TIME, "hip": HIP})
    with pytest.raises(ConfigError, match=r"ref\.csv: no column 'knee'; a reference table needs "
                                          r"'time' and one column per joint \(hip, knee\); it "
                                          r"has time, hip$"):
        read_table(path, JOINTS)


def test_unreadable_files_are_one_line(tmp_path):
    with pytest.raises(ConfigError, match=r"nothing\.csv: no such table file"):
        read_table(tmp_path / "nothing.csv", JOINTS)
    with pytest.raises(ConfigError, match=r"ref\.txt: unknown table format '\.txt'"):
        read_table(tmp_path / "ref.txt", JOINTS)
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    with pytest.raises(ConfigError, match=r"bad\.h5: cannot read as hdf5: ") as err:
        read_table(bad, JOINTS)
    assert "\n" not in str(err.value)


def test_a_text_column_is_refused(tmp_path):
    path = tmp_path / "ref.csv"
    path.write_text("time,hip,knee\n0,a,1\n1,b,2\n")
    with pytest.raises(ConfigError, match=r"ref\.csv: column 'hip' is not numeric"):
        read_table(path, JOINTS)
