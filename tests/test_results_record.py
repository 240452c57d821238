"""Run records: exact round trip, pandas view, atomic writes, clear errors on bad files."""

import contextlib
import io
import json

import h5py
import numpy as np
import pytest
from short_scenarios import (
    FAULT_EXAMPLES,
    LEG_CONTACT,
    PAPER_FIG,
    PUMP_SUPPLY,
    SENSED_LEG,
    SHORT_CONTACT,
    SHORT_FIG,
)

import hydftc
import hydftc.cli
from hydftc import RecordError, build_scenario, load_config, load_run, simulate
from hydftc.analysis.metrics import run_metrics
from hydftc.diagnosers.alarms import ALARM_SIZE
from hydftc.faults import fault_types
from hydftc.results.record import FAULT_UNITS, FIELDS, FORMAT_NAME, FORMAT_VERSION, Signal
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
    names = [a.name for a in scenario.robot.valve_actuators]
    expected = run_metrics(result.trace, result.config, names, result.wall_time,
                           result.real_time_factor).to_dict()
    assert loaded.stored_metrics == json.loads(json.dumps(expected))
    assert loaded.metrics.to_dict() == expected == result.metrics.to_dict()
    assert loaded.format_version == FORMAT_VERSION and loaded.signals == {}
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
            if dataset.size:  # one of no columns (no contact here) is stored contiguous
                assert dataset.compression == "gzip" and dataset.shuffle
        assert f["record/pressure_cap"].attrs["unit"] == "Pa"
        assert f["full_rate/error"].shape[0] == 5 * f["record/time"].shape[0]


def test_precomputed_metrics_and_names_are_stored(run, tmp_path):
    _, result = run
    path = result.replace(joint_names=("a", "b"), actuator_names=("c1", "c2"),
                          stored_metrics={"custom": 1.0}).save(tmp_path / "r.h5")
    loaded = load_run(path)
    assert loaded.stored_metrics == {"custom": 1.0}
    assert loaded.joint_names == ("a", "b") and loaded.actuator_names == ("c1", "c2")


def test_metrics_null_when_windows_hold_no_sample(run, tmp_path):
    _, result = run
    config = {**result.config, "metrics": {**result.config["metrics"],
                                           "healthy_window": [5.0, 15.0]}}
    path = result.replace(config=config).save(tmp_path / "r.h5")
    assert load_run(path).stored_metrics is None
    with h5py.File(path, "r") as f:
        assert "holds no controller sample" in f.attrs["metrics_error"]


@pytest.mark.parametrize(("duration", "rows"), [(0.05, 50), (5e-5, 0)],
                         ids=["fifty_records", "no_record"])
def test_a_run_without_faults_saves_and_loads(tmp_path, duration, rows):
    """No fault: a zero-width fault dataset (h5py cannot chunk it); no sample: zero rows."""
    windows = {"metrics.healthy_window": [0.0, duration / 3],
               "metrics.faulty_window": [duration / 2, duration]}
    config = load_config(CONFIG, {**SHORT, **windows, "simulation.duration": duration,
                                  "faults": []})
    result = simulate(build_scenario(config), "proposed")
    assert result.trace.fault_value.shape == (rows, 0)
    path = result.save(tmp_path / "healthy.h5")
    loaded = load_run(path)
    for name in Trace._fields:
        np.testing.assert_array_equal(getattr(loaded.trace, name), getattr(result.trace, name),
                                      err_msg=name)
    assert loaded.config["faults"] == [] and len(loaded.trace.error_time) == 5 * rows
    frame = loaded.to_pandas()
    # 17 record signals per joint or valve, the error, the alarm row; no fault column
    assert frame.shape == (rows, 18 * result.n + ALARM_SIZE)
    assert list(frame.columns) == list(result.to_pandas().columns)
    with h5py.File(path, "r") as f:
        assert f["record/fault_value"].shape == (rows, 0)
        assert f["record/position"].compression == ("gzip" if rows else None)
    if not rows:  # no sample in the windows: the record says why it holds no metrics
        assert loaded.stored_metrics is None
        with h5py.File(path, "r") as f:
            assert "(the run has no sample)" in f.attrs["metrics_error"]
    assert load_run(loaded.save(tmp_path / "again.h5")).trace.fault_value.shape == (rows, 0)


def test_to_pandas_names_columns_after_joints_and_actuators(saved):
    _, loaded = saved
    frame = loaded.to_pandas()
    rows, n = loaded.trace.position.shape
    faults = len(loaded.config["faults"])  # one column per faults[k]: its true value
    # 17 record signals per joint or valve, the error, the alarm row, the faults
    assert frame.shape == (rows, 18 * n + ALARM_SIZE + faults)
    assert "fault[faults[0] internal_leakage hip_cylinder] [m^3/(s sqrt(Pa))]" in frame.columns
    assert frame.index.name == "time"
    np.testing.assert_array_equal(frame.index.to_numpy(), loaded.trace.time)
    assert list(frame.columns[:4]) == ["q[hip_fe] [rad]", "q[knee_fe] [rad]",
                                       "q_d[hip_fe] [rad]", "q_d[knee_fe] [rad]"]
    for column in ("P1[hip_cylinder] [Pa]", "P2[knee_cylinder] [Pa]", "u[hip_cylinder] [V]",
                   "x4_hat[knee_fe] [rad/s^2]", "x5[hip_cylinder] [N/s]",
                   "s[knee_cylinder] [-]", "e[hip_fe] [rad]"):
        assert column in frame.columns, column
    np.testing.assert_array_equal(frame["P2[knee_cylinder] [Pa]"].to_numpy(),
                                  loaded.trace.pressure_rod[:, 1])
    # the error at the record rows is the full-rate error at the same times
    every = len(loaded.trace.error_time) // rows
    np.testing.assert_array_equal(frame["e[knee_fe] [rad]"].to_numpy(),
                                  loaded.trace.error[::every, 1])
    assert frame.attrs["units"]["P1[hip_cylinder] [Pa]"] == "Pa"
    assert set(frame.attrs["units"]) == {"time", *frame.columns}
    full = loaded.to_pandas("full")
    assert list(full.columns) == ["e[hip_fe] [rad]", "e[knee_fe] [rad]"]
    assert len(full) == len(loaded.trace.error_time)
    with pytest.raises(hydftc.ConfigError, match="rate 'fast' is not one of record, full"):
        loaded.to_pandas("fast")


@pytest.fixture(scope="module")
def every_fault(tmp_path_factory):
    """A short run with one fault of every registered type, saved: (RunResult, path)."""
    faults = [FAULT_EXAMPLES[name] for name in fault_types.names()]
    overrides = {**SHORT, **PUMP_SUPPLY, "faults": faults, "robot.urdf": str(SENSED_LEG)}
    result = simulate(build_scenario(load_config(CONFIG, overrides)), "proposed")
    return result, result.save(tmp_path_factory.mktemp("faults") / "every_fault.h5")


def test_fault_columns_carry_the_unit_of_their_type(every_fault):
    """Each fault[...] column has its type's unit, simulated, in the file and loaded back."""
    result, path = every_fault
    units = [fault_types.get(f["type"]).value_unit(f) for f in result.config["faults"]]
    assert units == ["m^3/(s sqrt(Pa))", "m^3/(s sqrt(Pa))", "Pa", "-", "V", "-", "-", "rad",
                     "-", "Pa"]
    labels = [f"faults[{k}] {name}" for k, name in enumerate(fault_types.names())]
    for run in (result, load_run(path)):
        frame = run.to_pandas()
        columns = [c for c in frame.columns if c.startswith("fault[")]
        assert len(columns) == len(units)
        for column, label, unit in zip(columns, labels, units, strict=True):
            assert column.startswith(f"fault[{label} ") and column.endswith(f"] [{unit}]")
            assert frame.attrs["units"][column] == run.units[column] == unit
    with h5py.File(path, "r") as f:
        assert f["record/fault_value"].attrs["unit"] == FAULT_UNITS
        assert json.loads(f["record/fault_value"].attrs["units"]) == units


def test_a_loaded_run_shows_the_units_its_record_stores(every_fault, tmp_path):
    """The units come from the file (as written), not from today's catalogue."""
    _, path = every_fault
    copy = tmp_path / "copy.h5"
    copy.write_bytes(path.read_bytes())
    stored = ["a", "b", "c", "d", "e", "f", "g", "h", "i", "j"]
    with h5py.File(copy, "a") as f:
        f["record/fault_value"].attrs["units"] = json.dumps(stored)
    loaded = load_run(copy)
    assert loaded.fault_units == tuple(stored)
    assert [c.rsplit(" [", 1)[1] for c in loaded.to_pandas().columns
            if c.startswith("fault[")] == [f"{u}]" for u in stored]
    with h5py.File(loaded.save(tmp_path / "resaved.h5"), "r") as f:
        assert json.loads(f["record/fault_value"].attrs["units"]) == stored
    # a new config (other faults) drops them: its own faults' units
    assert loaded.replace(config=loaded.config).fault_units[0] == "m^3/(s sqrt(Pa))"


def test_a_record_without_fault_units_reads_them_from_its_config(every_fault, tmp_path):
    """A record written before the units were stored: its fault types give them."""
    result, path = every_fault
    copy = tmp_path / "old.h5"
    copy.write_bytes(path.read_bytes())
    with h5py.File(copy, "a") as f:
        del f["record/fault_value"].attrs["units"]
    loaded = load_run(copy)
    assert loaded.stored_fault_units is None
    assert loaded.fault_units == result.fault_units
    assert list(loaded.to_pandas().columns) == list(result.to_pandas().columns)


@pytest.mark.parametrize(("value", "match"), [
    ('["Pa"]', r"attribute 'units' of record/fault_value = \['Pa'\]; expected a list of 10 "
               r"unit strings, one per faults\[k\]"),
    ("{not json", r"attribute 'units' of record/fault_value is not valid JSON"),
])
def test_damaged_fault_units_are_refused(every_fault, tmp_path, value, match):
    copy = tmp_path / "bad.h5"
    copy.write_bytes(every_fault[1].read_bytes())
    with h5py.File(copy, "a") as f:
        f["record/fault_value"].attrs["units"] = value
    with pytest.raises(RecordError, match=match):
        load_run(copy)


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
        result.save(target)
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
        result.save(tmp_path / "new.h5")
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
    with pytest.raises(RecordError, match=r"future\.h5: record format version 3 is not"):
        load_run(path)


def test_text_file_and_missing_file(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("not a record\n")
    with pytest.raises(RecordError, match=r"notes\.txt: not a readable HDF5"):
        load_run(path)
    with pytest.raises(RecordError, match=r"missing\.h5: no such record file"):
        load_run(tmp_path / "missing.h5")
    assert issubclass(RecordError, ValueError) and issubclass(RecordError, hydftc.HydftcError)


# --------------------------------------------------------------------------- damaged records
def _copy(saved, tmp_path, name="damaged.h5"):
    path = tmp_path / name
    path.write_bytes(saved[0].read_bytes())
    return path


@pytest.mark.parametrize(("dataset", "row", "value", "match"), [
    ("record/time", 3, np.nan, r"dataset record/time has a non-finite time \(nan at row 3\)"),
    ("full_rate/time", 10, 0.0, r"dataset full_rate/time is not increasing at row 10"),
])
def test_damaged_time_axis_is_refused(saved, tmp_path, dataset, row, value, match):
    path = _copy(saved, tmp_path)
    with h5py.File(path, "a") as f:
        f[dataset][row] = value
    with pytest.raises(RecordError, match=r"damaged\.h5: " + match):
        load_run(path)


def test_joint_names_of_the_wrong_length_are_refused(saved, tmp_path):
    path = _copy(saved, tmp_path)
    with h5py.File(path, "a") as f:
        f.attrs["joint_names"] = json.dumps(["hip_fe"])  # 2 valves on 1 joint: the shapes
    with pytest.raises(RecordError, match=r"dataset record/position has shape \(\d+, 2\), "
                       r"expected \(\d+, 1\) .* the 1 joint and 2 actuator names\)$"):
        load_run(path)
    with h5py.File(path, "a") as f:
        f.attrs["joint_names"] = json.dumps(["a", "b", "c"])
    with pytest.raises(RecordError, match=r"'actuator_names' lists 2 names for 3 joints "
                       r"\['a', 'b', 'c'\]; expected one per valve, at least one per joint$"):
        load_run(path)
    with h5py.File(path, "a") as f:
        f.attrs["joint_names"] = json.dumps(["a", "b", "c"])
        f.attrs["actuator_names"] = json.dumps(["x", "y", "z"])
    with pytest.raises(RecordError, match=r"dataset record/position has shape \(\d+, 2\), "
                       r"expected \(\d+, 3\)"):
        load_run(path)


@pytest.mark.parametrize("value, kind", [("[1, 2]", "list"), ('"text"', "str"), ("3", "int")])
def test_config_of_the_wrong_json_type_is_refused(saved, tmp_path, value, kind):
    path = _copy(saved, tmp_path)
    with h5py.File(path, "a") as f:
        f.attrs["config"] = value
    with pytest.raises(RecordError, match=rf"attribute 'config' is a JSON {kind}, expected an "
                       r"object"):
        load_run(path)


def test_config_without_its_sections_is_refused(saved, tmp_path):
    path = _copy(saved, tmp_path)
    with h5py.File(path, "a") as f:
        f.attrs["config"] = json.dumps({"robot": {"urdf": "x.urdf"}})
    with pytest.raises(RecordError, match=r"'config' is not a hydftc configuration .*simulation"):
        load_run(path)


def test_damaged_config_gives_one_line_in_plot_and_replay(saved, tmp_path):
    path = _copy(saved, tmp_path)
    with h5py.File(path, "a") as f:
        f.attrs["config"] = json.dumps([])
    for argv in (["plot", str(path), "--out", str(tmp_path / "fig")],
                 ["replay", str(path), "--html", str(tmp_path / "r.html")]):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = hydftc.cli.main(argv)
        assert code == 2, argv
        lines = err.getvalue().splitlines()
        assert len(lines) == 1 and "attribute 'config' is a JSON list" in lines[0], argv


@pytest.mark.parametrize("dataset", ["record/position", "record/switch", "record/time",
                                     "full_rate/error", "full_rate/time"])
def test_reshaped_dataset_is_blamed_itself(saved, tmp_path, dataset):
    path = _copy(saved, tmp_path)
    with h5py.File(path, "a") as f:
        data = f[dataset][()]
        del f[dataset]
        f[dataset] = data.reshape(-1) if data.ndim == 2 else data.reshape(-1, 1)
    with pytest.raises(RecordError, match=rf"dataset {dataset} has shape"):
        load_run(path)


def test_version_1_record_is_migrated(saved, tmp_path):
    path = _copy(saved, tmp_path, "old.h5")
    with h5py.File(path, "a") as f:  # a version-1 file: no signals group, no column names
        f.attrs["format_version"] = 1
        del f["signals"]
        for field in FIELDS:
            del f[field.path].attrs["columns"]
    old, new = load_run(path), saved[1]
    assert old.format_version == 1 and old.signals == {}
    assert old.joint_names == new.joint_names and old.config == new.config
    for name in Trace._fields:
        np.testing.assert_array_equal(getattr(old.trace, name), getattr(new.trace, name))
    resaved = load_run(old.save(tmp_path / "resaved.h5"))
    assert resaved.format_version == FORMAT_VERSION


def test_named_signals_round_trip(run, tmp_path):
    _, result = run
    rows = len(result.trace.time)
    values = np.arange(rows * 2.0).reshape(rows, 2)
    signal = Signal(values, "m^3/(s sqrt(Pa))", "a test signal", "record",
                    ("hip_cylinder", "knee_cylinder"))
    loaded = load_run(result.replace(signals={"leak": signal}).save(tmp_path / "s.h5"))
    np.testing.assert_array_equal(loaded.signals["leak"].values, values)
    assert loaded.signals["leak"]._replace(values=None) == signal._replace(values=None)
    assert "leak[knee_cylinder] [m^3/(s sqrt(Pa))]" in loaded.to_pandas().columns
    with h5py.File(tmp_path / "s.h5", "a") as f:
        f["signals/leak"].attrs["rate"] = "hourly"
    with pytest.raises(RecordError, match=r"signals/leak has rate 'hourly'"):
        load_run(tmp_path / "s.h5")


@pytest.fixture(scope="module")
def contact_run():
    """A short run of the leg standing on the floor (configs/leg_contact.toml)."""
    return simulate(build_scenario(load_config(LEG_CONTACT, SHORT_CONTACT)), "bc2")


def test_contact_force_is_recorded_and_round_trips(contact_run, tmp_path):
    forces = contact_run.trace.contact_force
    assert forces.shape == (len(contact_run.trace.time), 3)
    assert np.isfinite(forces).all() and (forces[:, 2] > 0.0).all()  # the floor pushes up
    loaded = load_run(contact_run.save(tmp_path / "contact.h5"))
    np.testing.assert_array_equal(loaded.trace.contact_force, forces)
    columns = loaded.to_pandas().columns
    assert "F_c[contact[0] foot z] [N]" in columns
    with h5py.File(tmp_path / "contact.h5", "r") as f:
        assert f["record/contact_force"].attrs["unit"] == "N"


def test_a_record_without_contact_forces_reads_them_as_nan(contact_run, saved, tmp_path):
    path = contact_run.save(tmp_path / "older.h5")
    with h5py.File(path, "a") as f:  # written before contacts were recorded
        del f["record/contact_force"]
    older = load_run(path)
    assert older.trace.contact_force.shape == contact_run.trace.contact_force.shape
    assert np.isnan(older.trace.contact_force).all()
    assert saved[1].trace.contact_force.shape == (len(saved[1].trace.time), 0)  # no contact
