"""Run records: exact round trip, pandas view, atomic writes, clear errors on bad files."""

import json

import h5py
import numpy as np
import pytest
from short_scenarios import PAPER_FIG, SHORT_FIG

import hydftc
from hydftc import RecordError, build_scenario, load_config, load_run, simulate
from hydftc.metrics import run_metrics
from hydftc.record import FIELDS, FORMAT_NAME, FORMAT_VERSION, save_run
from hydftc.simulation.trace import Trace

CONFIG = PAPER_FIG
SHORT = SHORT_FIG


@pytest.fixture(scope="module")
def run():
    """One short simulated run: (scenario, RunResult)."""
    scenario = build_scenario(load_config(CONFIG, SHORT))
    return scenario, simulate(scenario, "proposed")


@pytest.fixture(scope="module")
def saved(run, tmp_path_factory):
    """The run saved once (names read from the config's robot) and loaded back."""
    path = run[1].save(tmp_path_factory.mktemp("record") / "proposed.h5")
    return path, load_run(path)


def test_round_trip_is_exact(run, saved):
    scenario, result = run
    path, loaded = saved
    assert isinstance(loaded.trace, Trace)
    for name in Trace._fields:
        np.testing.assert_array_equal(getattr(loaded.trace, name), getattr(result.trace, name),
                                      err_msg=name)
        assert getattr(loaded.trace, name).dtype == np.float64
    assert loaded.config == result.config
    assert loaded.controller == "proposed" and loaded.backend == result.backend
    assert loaded.wall_time == result.wall_time
    names = [a.name for a in scenario.robot.actuators]
    expected = run_metrics(result.trace, result.config, names, result.wall_time,
                           result.real_time_factor).to_dict()
    assert loaded.metrics == json.loads(json.dumps(expected))
    assert loaded.joint_names == scenario.robot.joint_names
    assert loaded.actuator_names == tuple(names)
    assert set(loaded.versions) >= {"hydftc", "pinocchio", "numpy", "numba"}
    assert loaded.versions["hydftc"] == hydftc.__version__


def test_file_layout_is_self_describing(saved):
    path, _ = saved
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == FORMAT_NAME and f.attrs["format_version"] == FORMAT_VERSION
        assert f.attrs["noise_seed"] == 0
        for field in FIELDS:
            dataset = f[field.path]
            assert dataset.attrs["unit"] == field.unit
            assert dataset.compression == "gzip" and dataset.shuffle
        assert f["record/pressure_cap"].attrs["unit"] == "Pa"
        assert f["full_rate/error"].shape[0] == 5 * f["record/time"].shape[0]


def test_precomputed_metrics_and_names_are_stored(run, tmp_path):
    _, result = run
    path = save_run(result, tmp_path / "r.h5", ("a", "b"), ("c1", "c2"), {"custom": 1.0})
    loaded = load_run(path)
    assert loaded.metrics == {"custom": 1.0}
    assert loaded.joint_names == ("a", "b") and loaded.actuator_names == ("c1", "c2")


def test_metrics_null_when_windows_hold_no_sample(run, tmp_path):
    _, result = run
    config = {**result.config, "metrics": {**result.config["metrics"],
                                           "healthy_window": [5.0, 15.0]}}
    path = result._replace(config=config).save(tmp_path / "r.h5")
    assert load_run(path).metrics is None
    with h5py.File(path, "r") as f:
        assert "holds no controller sample" in f.attrs["metrics_error"]


def test_to_pandas(saved):
    _, loaded = saved
    frame = loaded.to_pandas()
    rows, n = loaded.trace.position.shape
    assert frame.shape == (rows, 13 * n)
    assert frame.index.name == "time"
    np.testing.assert_array_equal(frame.index.to_numpy(), loaded.trace.time)
    assert list(frame.columns[:6]) == ["q_1", "q_2", "q_d_1", "q_d_2", "v_1", "v_2"]
    for column in ("P1_1", "P2_2", "u_1", "x4_hat_2", "x5_1", "C_t_hat_1", "C_t_2", "s_2"):
        assert column in frame.columns
    np.testing.assert_array_equal(frame["P2_2"].to_numpy(), loaded.trace.pressure_rod[:, 1])
    assert frame.attrs["units"]["P1_1"] == "Pa" and frame.attrs["units"]["q_1"] == "rad"
    assert set(frame.attrs["units"]) == set(frame.columns)


def test_crash_mid_write_keeps_previous_file_and_leaves_no_temp(run, saved, tmp_path,
                                                                 monkeypatch):
    _, result = run
    target = tmp_path / "proposed.h5"
    target.write_bytes(saved[0].read_bytes())
    before = target.read_bytes()
    original = h5py.Group.create_dataset
    calls = []

    def failing(self, name, *args, **kwargs):
        calls.append(name)
        if len(calls) == 5:
            raise OSError("disk full (simulated)")
        return original(self, name, *args, **kwargs)

    monkeypatch.setattr(h5py.Group, "create_dataset", failing)
    with pytest.raises(OSError, match="simulated"):
        result.save(target, joint_names=("a", "b"), actuator_names=("c", "d"))
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["proposed.h5"]
    monkeypatch.undo()
    np.testing.assert_array_equal(load_run(target).trace.error, result.trace.error)


def test_crash_on_a_new_path_leaves_nothing(run, tmp_path, monkeypatch):
    _, result = run

    def failing(self, *args, **kwargs):
        raise RuntimeError("crash")

    monkeypatch.setattr(h5py.Group, "create_dataset", failing)
    with pytest.raises(RuntimeError):
        result.save(tmp_path / "new.h5", joint_names=("a", "b"), actuator_names=("c", "d"))
    assert list(tmp_path.iterdir()) == []


def test_truncated_file(saved, tmp_path):
    path = tmp_path / "truncated.h5"
    data = saved[0].read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(RecordError, match=r"truncated\.h5: not a readable HDF5 run record"):
        load_run(path)


def test_damaged_data_file(saved, tmp_path):
    path = tmp_path / "damaged.h5"
    data = bytearray(saved[0].read_bytes())
    data[len(data) // 3: len(data) // 3 + 4096] = bytes(4096)  # zero a block inside the data
    path.write_bytes(bytes(data))
    with pytest.raises(RecordError, match=r"damaged\.h5"):
        load_run(path)


def test_foreign_hdf5_file(tmp_path):
    path = tmp_path / "foreign.h5"
    with h5py.File(path, "w") as f:
        f["temperature"] = np.arange(3.0)
        f.attrs["instrument"] = "thermometer"
    with pytest.raises(RecordError, match=r"foreign\.h5: not a hydftc run record .*temperature"):
        load_run(path)


def test_incomplete_record(saved, tmp_path):
    path = tmp_path / "partial.h5"
    path.write_bytes(saved[0].read_bytes())
    with h5py.File(path, "a") as f:
        del f["record/switch"]
    with pytest.raises(RecordError, match=r"partial\.h5: incomplete .* record/switch"):
        load_run(path)


def test_newer_format_version(saved, tmp_path):
    path = tmp_path / "future.h5"
    path.write_bytes(saved[0].read_bytes())
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = FORMAT_VERSION + 1
    with pytest.raises(RecordError, match=r"future\.h5: record format version 2 is not"):
        load_run(path)


def test_text_file_and_missing_file(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("not a record\n")
    with pytest.raises(RecordError, match=r"notes\.txt: not a readable HDF5"):
        load_run(path)
    with pytest.raises(RecordError, match=r"missing\.h5: no such record file"):
        load_run(tmp_path / "missing.h5")
    assert issubclass(RecordError, ValueError) and issubclass(RecordError, hydftc.HydftcError)
