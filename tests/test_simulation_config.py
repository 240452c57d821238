"""Scenario configuration loading: validation messages and resolution."""

from pathlib import Path

import pytest

from hydftc.core.errors import ConfigError
from hydftc.simulation.config import load_config, resolve_config

MINIMAL = """
[robot]
urdf = "robots/hyq_leg.urdf"
[simulation]
duration = 2.0
[reference]
offset = [-0.2, 1.4]
amplitude = [0.5, 0.5]
period = [1.5, 1.5]
[controller.rate_differentiator]
lipschitz = 1.0e4
[controller.force_differentiator]
lipschitz = 1.0e8
[controller.alpha2_differentiator]
lipschitz = 1.0e8
[metrics]
healthy_window = [0.0, 1.0]
faulty_window = [1.0, 2.0]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    return path


def test_paper_config_resolves(paper_config_path):
    config = load_config(paper_config_path)
    assert config["simulation"]["duration"] == 100.0
    assert config["controller"]["min_authority"] == 1e3  # default filled in
    assert [f["actuator"] for f in config["faults"]] == ["hip_cylinder", "knee_cylinder"]
    assert config["noise"] == {"position_std": 0.0, "pressure_std": 0.0, "seed": 0}


def test_relative_robot_path_resolved_against_file(tmp_path):
    config = load_config(write(tmp_path, MINIMAL))
    assert config["robot"]["urdf"] == str((tmp_path / "robots/hyq_leg.urdf").resolve())
    assert Path(config["robot"]["urdf"]).is_absolute()


def test_overrides(paper_config_path):
    config = load_config(paper_config_path, {
        "simulation.duration": 3.0, "metrics.healthy_window": [0.5, 1.0],
        "metrics.faulty_window": [1.0, 3.0], "noise.seed": 7,
    })
    assert config["simulation"]["duration"] == 3.0
    assert config["metrics"]["healthy_window"] == [0.5, 1.0]
    assert config["noise"]["seed"] == 7


@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        ({"simulation.duratoin": 3.0},
         r"unknown key simulation\.duratoin; valid keys: .*did you mean 'duration'\?"),
        ({"controller.kk1": 3.0}, r"unknown key controller\.kk1;.*did you mean 'k1'\?"),
        ({"simulation.duration": "long"},
         r"simulation\.duration = 'long' must be a number \(0, 100000\] s"),
        ({"disturbances.joint_friction": 1}, r"disturbances\.joint_friction = 1 must be true or"),
        ({"simulation.controller_period": -1e-3},
         r"simulation\.controller_period = -0\.001 s is out of range; allowed \(0, 0\.1\] s"),
        ({"controller.k1": 0.0}, r"controller\.k1 = 0\.0 1/s is out of range; allowed \(0, inf\]"),
        ({"faults": [{"actuator": "hip_cylinder", "onset": 1.0, "final": 1.0}]},
         r"faults\[0\]\.magnitude = 1\.0 m\^3/\(s sqrt\(Pa\)\) is out of range; "
         r"allowed \[0, 1e-06\]"),
        ({"simulation.initial_velocity": "fast"},
         r"simulation\.initial_velocity = 'fast' is not allowed; one of 'reference', 'rest'"),
        ({"simulation.integrator": "rk45"},
         r"simulation\.integrator = 'rk45' is not allowed; one of 'rk4', 'bs3'"),
        ({"simulation.rtol": 0.0},
         r"simulation\.rtol = 0\.0 - \(relative\) is out of range; allowed \[1e-12, 0\.1\]"),
        ({"simulation.atol": 1.0},
         r"simulation\.atol = 1\.0 - \(of 1 rad, 1 rad/s, P_s\) is out of range; "
         r"allowed \[1e-15, 0\.1\]"),
        ({"simulation.plant_step": 5e-4, "simulation.controller_period": 2e-4},
         r"simulation\.plant_step = 0\.0005 s must not exceed simulation\.controller_period"),
        ({"metrics.faulty_window": [70.0, 120.0]},
         r"metrics\.faulty_window = \[70\.0, 120\.0\] s must satisfy start < end <= "
         r"simulation\.duration = 100\.0 s"),
        ({"metrics.healthy_window": [40.0, 10.0]}, r"metrics\.healthy_window = \[40\.0, 10\.0\]"),
        ({"metrics.healthy_window": [1.0]},
         r"metrics\.healthy_window = \[1\.0\] must be a list of 2"),
        ({"disturbances.external_force": [1.0, 2.0]}, r"external_force = .* list of 3 numbers"),
        ({"faults": {"actuator": "x"}}, r"faults must be an array of tables"),
        ({"valve.model": "third_order"},
         r"valve\.model = 'third_order' is not allowed; one of 'ideal', 'second_order'"),
        ({"valve.damping_ratio": -0.5},
         r"valve\.damping_ratio\[0\] = -0\.5 is out of range; allowed \(0, 10\]"),
        ({"controller.rate_differentiator.order": 3},
         r"controller\.rate_differentiator\.order = 3 is out of range; allowed \[1, 2\]"),
    ],
)
def test_invalid_values(paper_config_path, overrides, pattern):
    with pytest.raises(ConfigError, match=pattern) as info:
        load_config(paper_config_path, overrides)
    assert str(info.value).startswith(str(paper_config_path))


def test_missing_required_key(tmp_path):
    text = MINIMAL.replace("duration = 2.0\n", "")
    with pytest.raises(ConfigError, match=r"scenario\.toml: missing required key "
                                          r"simulation\.duration \(\(0, 100000\] s\)"):
        load_config(write(tmp_path, text))


def test_missing_required_fault_field(tmp_path):
    text = MINIMAL + '[[faults]]\nactuator = "hip_cylinder"\nfinal = 1e-9\n'
    with pytest.raises(ConfigError, match=r"missing required key faults\[0\]\.onset"):
        load_config(write(tmp_path, text))


def test_unreadable_file(tmp_path):
    with pytest.raises(ConfigError, match=r"nope\.toml: cannot read configuration \(No such file"):
        load_config(tmp_path / "nope.toml")


def test_invalid_toml(tmp_path):
    with pytest.raises(ConfigError, match=r"scenario\.toml: invalid TOML: .*line 2"):
        load_config(write(tmp_path, "[simulation]\nduration = = 3\n"))


def test_section_must_be_table():
    with pytest.raises(ConfigError, match=r"^inline: simulation must be a table"):
        resolve_config({"robot": {"urdf": "x.urdf"}, "simulation": 3}, Path("."), "inline")


def test_missing_path_names_its_kind():
    with pytest.raises(ConfigError, match=r"^inline: missing required key robot\.urdf "
                                          r"\(a path string\)$"):
        resolve_config({}, Path("."), "inline")


def test_unknown_top_level_section(tmp_path):
    with pytest.raises(ConfigError, match=r"unknown key simulaton; valid keys: robot, "
                                          r"simulation, .*did you mean 'simulation'\?"):
        load_config(write(tmp_path, MINIMAL + "[simulaton]\nx = 1\n"))


def test_override_list_indices(paper_config_path):
    config = load_config(paper_config_path, {
        "faults[0].final": 0.5e-9, "faults[1]": {"actuator": "knee_cylinder", "onset": 70.0,
                                                  "final": 1e-9, "profile": "step"},
    })
    assert config["faults"][0]["magnitude"] == 0.5e-9  # "final": the older name of it
    assert config["faults"][0]["onset"] == 40.0  # untouched
    assert config["faults"][1] == {"type": "internal_leakage", "actuator": "knee_cylinder",
                                   "profile": "step", "onset": 70.0, "magnitude": 1e-9,
                                   "rate": 0.5, "duration": 1.0, "period": 1.0, "duty": 0.5,
                                   "seed": 0}


def test_override_appends_at_list_end():
    from hydftc.simulation.config import apply_override

    data = {"faults": [{"actuator": "a"}]}
    apply_override(data, "faults[1].actuator", "b")
    apply_override(data, "extra[0]", 3)
    assert data == {"faults": [{"actuator": "a"}, {"actuator": "b"}], "extra": [3]}


@pytest.mark.parametrize(("key", "pattern"), [
    ("faults[5].final", r"index 5 is out of range; faults has 2 entries"),
    ("simulation[0]", r"simulation is not a list"),
    ("faults.final", r"faults is not a table"),
    ("simulation.duration.x", r"simulation.duration is a value"),
    ("faults[x].final", r"must be a name optionally followed by list indices"),
    ("a..b", r"must be a name"),
])
def test_override_errors(paper_config_path, key, pattern):
    with pytest.raises(ConfigError, match=pattern):
        load_config(paper_config_path, {key: 1.0})


# --------------------------------------------------------------------------- robustness (issue 13)
def test_reference_outside_joint_range_refused_at_load(paper_config_path):
    with pytest.raises(ConfigError, match=r"^\S*paper_tables\.toml: reference of joint 'hip_fe' "
                       r"leaves its range at t = 0 s: q_d = 3 rad, allowed \[-1\.22173, "
                       r"0\.872665\] rad \(hyq_leg\.urdf <limit>\); change reference\.offset\[0\]"):
        load_config(paper_config_path, {"reference.offset": [3.0, 1.4]})
    with pytest.raises(ConfigError, match=r"joint 'knee_fe' leaves its range at t = 0\.013 s: "
                       r"q_d = 2\.44356 rad"):
        load_config(paper_config_path, {"reference.amplitude": [0.5, 1.2], "reference.phase": 1.0})


def test_reference_range_checked_when_the_scenario_is_built(paper_config_path):
    from hydftc.simulation.setup import build_scenario

    config = load_config(paper_config_path)
    config["reference"]["amplitude"] = [0.5, 1.1]  # edited after validation, as from Python
    with pytest.raises(ConfigError, match=r"^reference of joint 'knee_fe' leaves its range at "
                       r"t = 0\.\d+ s: q_d = 2\.44\d+ rad"):
        build_scenario(config)


def test_reference_at_its_limit_is_accepted(paper_config_path):
    # knee range [0.349066, 2.443461] rad: offset +- amplitude touching the upper limit
    upper = 2.443460952792061
    load_config(paper_config_path, {"reference.offset": [-0.2, upper - 0.5]})


@pytest.mark.parametrize(("window", "onset", "ok"), [
    ([10.0, 40.0], 40.0, True), ([10.0, 40.5], 40.0, False), ([40.0, 50.0], 40.0, False),
    ([45.0, 50.0], 40.0, True),  # fault before the window (e.g. from t = 0): allowed, A26
])
def test_healthy_window_must_end_before_the_onsets(paper_config_path, window, onset, ok):
    overrides = {"metrics.healthy_window": window, "faults[0].onset": onset}
    if ok:
        load_config(paper_config_path, overrides)
        return
    with pytest.raises(ConfigError, match=r"metrics\.healthy_window = \[\S+, \S+\] s contains "
                       r"the onset of faults\[0\] \(internal_leakage at 40\.0 s\)"):
        load_config(paper_config_path, overrides)


def test_fault_of_size_zero_may_sit_in_the_healthy_window(paper_config_path):
    load_config(paper_config_path, {"faults[0].final": 0.0, "faults[0].onset": 20.0})


def test_non_utf8_config_is_one_line(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes("# caf\xe9\n[simulation]\nduration = 1.0\n".encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1\.toml: configuration is not UTF-8 text "
                       r"\(byte 0xe9 at offset 5\); TOML files must be UTF-8$"):
        load_config(path)


@pytest.mark.parametrize("text", [
    "a = " + "{b = " * 3000 + "1" + "}" * 3000,
    "a = " + "[" * 3000 + "1" + "]" * 3000,
])
def test_deeply_nested_toml_is_one_line(tmp_path, text):
    path = tmp_path / "deep.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"deep\.toml: invalid TOML: values nested too deep"):
        load_config(path)


def test_deep_table_headers_are_one_line(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("[" + ".".join(["a"] * 3000) + "]\nx = 1\n")
    with pytest.raises(ConfigError, match=r"deep\.toml: a\.a\.a.*\.\.\. is nested 33 levels "
                       r"deep; hydftc files nest at most 32 levels$"):
        load_config(path)


@pytest.mark.parametrize("key", ["simulation.plant_step", "simulation.controller_period"])
def test_denormal_steps_are_refused(paper_config_path, key):
    """Found by the config fuzz test: 5e-324 s gave an OverflowError in the runner."""
    with pytest.raises(ConfigError, match=rf"{key} = 5e-324 s gives .* = inf "):
        load_config(paper_config_path, {"simulation.plant_step": 5e-324, key: 5e-324})


def test_a_waypoint_reference_out_of_range_is_refused_at_load(paper_config_path):
    waypoints = [{"time": 0.0, "position": [-0.2, 1.4]}, {"time": 2.0, "position": [-0.2, 2.6]}]
    with pytest.raises(ConfigError, match=r"^\S*paper_tables\.toml: reference of joint 'knee_fe' "
                       r"leaves its range at t = 1\.\d+ s: q_d = 2\.44\d+ rad, .*; move the "
                       r"reference of joint 1 inside the joint's range$"):
        load_config(paper_config_path, {"reference": {"kind": "waypoints",
                                                      "waypoints": waypoints}})


def test_a_table_without_a_joint_column_names_both_files(tmp_path, paper_config_path):
    table = tmp_path / "ref.csv"
    table.write_text("time,hip_fe\n0,0\n1,0\n")
    with pytest.raises(ConfigError, match=r"^\S*paper_tables\.toml: \S*ref\.csv: no column "
                       r"'knee_fe'; a reference table needs 'time' and one column per joint "
                       r"\(hip_fe, knee_fe\); it has time, hip_fe$"):
        load_config(paper_config_path, {"reference": {"kind": "table", "file": str(table)}})


def test_reference_with_an_overflowing_frequency_is_refused(paper_config_path):
    """Found by the config fuzz test: period 1e-310 s gave omega = inf, a NaN q_d."""
    with pytest.raises(ConfigError, match=r"reference of joint 'hip_fe' leaves its range at "
                       r"t = 0 s: q_d = nan rad"):
        load_config(paper_config_path, {"reference.period": [1e-310, 1.5]})
def included_config(tmp_path: Path, paper_config_path: Path, fragment: str) -> Path:
    """A copy of the paper's scenario (absolute robot path) that includes `fragment`."""
    urdf = (paper_config_path.parent.parent / "robots" / "hyq_leg.urdf").resolve()
    text = paper_config_path.read_text().replace('"../robots/hyq_leg.urdf"', f'"{urdf}"')
    (tmp_path / "fragment.toml").write_text(fragment)
    return write(tmp_path, 'include = ["fragment.toml"]\n' + text)


def test_include_fragment_overrides_the_file(tmp_path, paper_config_path):
    path = included_config(tmp_path, paper_config_path, (
        "[controller]\ndetection_threshold = [1.1e4, 1.2e4]\nidentifier_gain = [9e-29, 5e-29]\n"
    ))
    ctl = load_config(path)["controller"]
    assert ctl["detection_threshold"] == [1.1e4, 1.2e4]  # the file says 2e4
    assert ctl["identifier_gain"] == [9e-29, 5e-29]
    assert ctl["k1"] == 70.0  # untouched keys keep the file's values
    # --set still wins over both
    assert load_config(path, {"controller.k1": 50.0})["controller"]["k1"] == 50.0


def test_include_errors(tmp_path, paper_config_path):
    path = included_config(tmp_path, paper_config_path, "[controller]\nk9 = 1.0\n")
    with pytest.raises(ConfigError, match=r"unknown key controller\.k9"):
        load_config(path)
    bad = write(tmp_path, 'include = "fragment.toml"\n')
    with pytest.raises(ConfigError, match=r"include = 'fragment.toml' must be a list"):
        load_config(bad)
    missing = write(tmp_path, 'include = ["nowhere.toml"]\n')
    with pytest.raises(ConfigError, match=r"include 'nowhere.toml': cannot read"):
        load_config(missing)


def test_per_actuator_threshold_names_its_units(paper_config_path):
    with pytest.raises(ConfigError, match=r"detection_threshold\[1\] = -1.*N/s or N m/s"):
        load_config(paper_config_path, {"controller.detection_threshold": [2e4, -1.0]})


def test_overrides_are_not_modified(paper_config_path):
    """Found by the fuzz tests: a later dotted key edited the caller's list of faults."""
    faults = [{"actuator": "hip_cylinder", "onset": 40.0, "final": 1e-9}]
    load_config(paper_config_path, {"faults": faults, "faults[0].onset": 45.0})
    assert faults == [{"actuator": "hip_cylinder", "onset": 40.0, "final": 1e-9}]


PUMP = {"supply.model": "pump", "supply.pump_displacement": 1.5915e-7,
        "supply.pump_speed": 157.08, "supply.relief_pressure": 15.5e6,
        "supply.relief_gain": 5.0e-11, "supply.line_volume": 1.0e-4,
        "supply.accumulator_volume": 7.5e-5, "supply.accumulator_precharge": 10.0e6}


def test_supply_model_resolves(paper_config_path):
    supply = load_config(paper_config_path, PUMP)["supply"]
    assert supply["model"] == "pump" and supply["polytropic_exponent"] == 1.4


def test_accumulator_precharge_above_the_relief_pressure_is_one_line(paper_config_path):
    with pytest.raises(ConfigError, match=(
            r"^.*paper_tables\.toml: supply\.accumulator_precharge = 1\.6e\+07 Pa is outside "
            r"the allowed \(0, 1\.55e\+07\) Pa: an accumulator charges only below the relief "
            r"pressure \(supply\.relief_pressure = 1\.55e\+07 Pa\)$")):
        load_config(paper_config_path, {**PUMP, "supply.accumulator_precharge": 16e6})


def test_pump_model_needs_its_pump(paper_config_path):
    with pytest.raises(ConfigError, match=r"paper_tables\.toml: supply\.pump_speed = 0 must be "
                       r'> 0 with supply\.model = "pump"$'):
        load_config(paper_config_path, {**PUMP, "supply.pump_speed": 0.0})


def test_air_needs_cavitation(paper_config_path):
    with pytest.raises(ConfigError, match=r"simulation\.air_fraction = 0\.01 needs "
                       r"simulation\.cavitation = true"):
        load_config(paper_config_path, {"simulation.air_fraction": 0.01,
                                        "simulation.cavitation": False})


def test_contact_entries_resolve_with_their_kinds_defaults(paper_config_path):
    config = load_config(paper_config_path, {"contact": [
        {"frame": "foot", "point": [0.0, 0.0, -0.55]},
        {"kind": "soil", "frame": "lower_leg", "width": 0.2}]})
    plane, soil = config["contact"]
    assert plane["kind"] == "plane" and plane["friction"] == 0.8 and "width" not in plane
    assert soil["width"] == 0.2 and soil["cohesion"] == 5.0e3 and "friction" not in soil


@pytest.mark.parametrize(("entry", "pattern"), [
    ({"frame": "fot"}, r"paper_tables\.toml: contact\[0\]\.frame = 'fot' is not a frame of the "
                       r"robot; frames: .*foot.*; did you mean 'foot'\?$"),
    ({"frame": "foot", "kind": "sand"}, r"contact\[0\]\.kind: unknown contact kind 'sand'"),
    ({"frame": "foot", "friction": -1.0}, r"contact\[0\]\.friction = -1\.0 is out of range"),
    ({"frame": "foot", "cohesion": 1.0}, r"unknown key contact\[0\]\.cohesion"),
    ({"point": [0.0, 0.0, 0.0]}, r"missing required key contact\[0\]\.frame"),
])
def test_bad_contact_entries_are_one_line(paper_config_path, entry, pattern):
    with pytest.raises(ConfigError, match=pattern):
        load_config(paper_config_path, {"contact": [entry]})
