"""The <hydftc:actuator> annotation: parsed values and one-line errors on bad input."""

import re
from pathlib import Path

import numpy as np
import pytest
from urdf_edits import write_edited

from hydftc.core.errors import HydftcError, ModelError
from hydftc.model import ActuatorSpec, Robot, load_robot
from hydftc.model.annotations import NAME_PATTERN, NAMESPACE

HIP_END = "</hydftc:actuator>"


# --------------------------------------------------------------------------- parsed values
def test_leg_actuator_values_match_table2(leg: Robot) -> None:
    for spec in leg.valve_actuators:
        assert isinstance(spec, ActuatorSpec) and spec.kind == "cylinder"
        assert spec.area_cap == pytest.approx(2.01e-4, rel=1e-3)  # Table 2: 2.01 cm^2
        assert spec.area_rod == pytest.approx(1.23e-4, rel=5e-3)  # Table 2: 1.23 cm^2
        assert spec.area_cap == pytest.approx(np.pi * 0.016**2 / 4, rel=1e-15)
        assert spec.mid_length == pytest.approx(0.281 + 0.04, rel=1e-15)
        assert (spec.volume_cap, spec.volume_rod) == (9.65e-6, 5.88e-6)
        assert (spec.flow_gain, spec.spool_gain) == (4.65e-4, 3e-6)
        assert (spec.u_min, spec.u_max) == (-12.0, 12.0)
        assert (spec.supply_pressure, spec.return_pressure) == (16e6, 3e5)
        assert (spec.bulk_modulus, spec.leakage_nominal) == (1.25e9, 1e-15)
        assert (spec.viscous_friction, spec.coulomb_friction) == (50.0, 5.0)
    hip, knee = leg.valve_actuators
    assert (hip.joint, hip.joint_index, hip.base_frame, hip.rod_frame) == (
        "hip_fe", 0, "hip_cylinder_base", "hip_cylinder_rod",
    )  # fmt: skip
    assert (knee.joint, knee.joint_index) == ("knee_fe", 1)


def test_chamber_volumes_follow_mid_stroke_convention(leg: Robot) -> None:
    spec = leg.valve_actuators[0]
    assert spec.chamber_volumes(spec.mid_length) == (spec.volume_cap, spec.volume_rod)
    v1, v2 = spec.chamber_volumes(spec.mid_length + 0.01)
    assert v1 == pytest.approx(spec.volume_cap + 0.01 * spec.area_cap, rel=1e-12)
    assert v2 == pytest.approx(spec.volume_rod - 0.01 * spec.area_rod, rel=1e-12)


def test_volumes_stay_positive_over_leg_range(leg: Robot) -> None:
    for q1, q2 in np.linspace([leg.q_min[0], leg.q_min[1]], [leg.q_max[0], leg.q_max[1]], 101):
        c = leg.valve_positions(np.array([q1, q2]))
        for spec, ci in zip(leg.valve_actuators, c, strict=True):
            assert min(spec.chamber_volumes(ci)) > 0


def test_rotary_spec(planar3_rotary: Robot) -> None:
    spec = planar3_rotary.valve_actuators[2]
    assert spec.kind == "rotary" and spec.base_frame is None and spec.rod_frame is None
    assert spec.bore is None and spec.area_cap == spec.area_rod == 2e-5
    span = planar3_rotary.q_max[2] - planar3_rotary.q_min[2]
    assert (spec.mid_length, spec.stroke, spec.retracted_length) == (0.0, span, -span / 2)


def test_spec_is_frozen(leg: Robot) -> None:
    with pytest.raises(AttributeError):
        leg.valve_actuators[0].bore = 0.02  # type: ignore[misc]


def test_any_namespace_prefix_works(tmp_path: Path, robots_dir: Path) -> None:
    text = (robots_dir / "hyq_leg.urdf").read_text().replace("hydftc:", "h:")
    text = text.replace("xmlns:hydftc=", "xmlns:h=")
    path = tmp_path / "hyq_leg.urdf"
    path.write_text(text)
    assert load_robot(path).end_effector == "foot"
    assert NAMESPACE in text


# --------------------------------------------------------------------------- bad input
def without_knee_actuator(text: str) -> str:
    start = text.index('<hydftc:actuator name="knee_cylinder"')
    end = text.index(HIP_END, start) + len(HIP_END)
    return text[:start] + text[end:]


BAD_EDITS = {
    "malformed_xml": ("</robot>", "</robt>", r"hyq_leg\.urdf: malformed XML"),
    "unbound_prefix": (
        ' xmlns:hydftc="https://github.com/hydftc/hydftc/urdf"',
        "",
        r"malformed XML.*declare xmlns:hydftc",
    ),
    "pinocchio_rejects": (
        '<parent link="upper_leg"/>',
        '<parent link="nolink"/>',
        r"^hyq_leg\.urdf: joint 'knee_fe': <parent link='nolink'> names no <link> of the file",
    ),
    "missing_attribute": (
        ' stroke="0.080"',
        "",
        r"<hydftc:cylinder> of actuator 'hip_cylinder': "
        r"missing attribute 'stroke'",
    ),
    "non_numeric": (
        'bore="0.016"',
        'bore="abc"',
        r"attribute 'bore' = 'abc' must be a decimal number \(xsd:double\) \[m\]",
    ),
    "negative_volume": (
        'volume_cap="9.65e-6"',
        'volume_cap="-1e-6"',
        r"attribute 'volume_cap' = -1e-06 m\^3 must be > 0",
    ),
    "zero_stroke": ('stroke="0.080"', 'stroke="0"', r"attribute 'stroke' = 0.0 m must be > 0"),
    "zero_bulk_modulus": (
        'bulk_modulus="1.25e9"',
        'bulk_modulus="0"',
        r"<hydftc:fluid> of actuator 'hip_cylinder': attribute 'bulk_modulus' "
        r"= 0.0 Pa must be > 0",
    ),
    "nan_value": ('flow_gain="4.65e-4"', 'flow_gain="NaN"', r"attribute 'flow_gain' = nan"),
    "python_nan": (
        'flow_gain="4.65e-4"', 'flow_gain="nan"',
        r"attribute 'flow_gain' = 'nan' must be a decimal number \(xsd:double\)",
    ),
    "digit_grouping": (
        'flow_gain="4.65e-4"', 'flow_gain="4_65e-4"',
        r"attribute 'flow_gain' = '4_65e-4' must be a decimal number \(xsd:double\)",
    ),
    "overflow": ('bore="0.016"', 'bore="1e400"', r"attribute 'bore' = inf m must be > 0"),
    "rod_ge_bore": (
        'rod="0.010"',
        'rod="0.02"',
        r"^hyq_leg\.urdf: <hydftc:cylinder> of actuator 'hip_cylinder': "
        r"attribute 'rod' "
        r"= 0\.02 m must be smaller than bore = 0\.016 m$",
    ),
    "unknown_joint": (
        'joint="hip_fe"',
        'joint="hip_fx"',
        r"attribute 'joint' = 'hip_fx' must be a non-fixed joint"
        r".*Did you mean 'hip_fe'",
    ),
    "unknown_frame": (
        'base="hip_cylinder_base"',
        'base="hip_cyl_base"',
        r"<hydftc:pivots> of actuator 'hip_cylinder': attribute 'base' = "
        r"'hip_cyl_base' is not a frame.*Did you mean 'hip_cylinder_base'",
    ),
    "u_min_ge_u_max": (
        'u_min="-12"',
        'u_min="12"',
        r"<hydftc:valve>.*attribute 'u_min' = 12.0 V must be smaller than u_max",
    ),
    "return_ge_supply": (
        'return_pressure="3e5"',
        'return_pressure="2e7"',
        r"attribute 'return_pressure' = 20000000.0 Pa must be smaller than "
        r"pressure = 16000000.0 Pa",
    ),
    "doubly_actuated": (
        'joint="knee_fe"',
        'joint="hip_fe"',
        r"joint 'knee_fe' is not actuated; every non-fixed joint needs one",
    ),
    "cylinder_on_continuous_joint": (
        'type="revolute"',
        'type="continuous"',
        r"<hydftc:actuator> 'hip_cylinder': attribute 'type' = 'cylinder' must be 'motor' on "
        r"continuous joint 'hip_fe' \(a cylinder has a limited range",
    ),
    "unsupported_joint": (
        'type="revolute"',
        'type="floating"',
        r"joint 'hip_fe' is of type 'floating' \(6 degrees of freedom\); allowed: revolute "
        r"\(with limits\), continuous \(driven by a motor\) and prismatic joints$",
    ),
    "stroke_below": (
        'retracted_length="0.281"',
        'retracted_length="0.285"',
        r"actuator 'hip_cylinder' on joint 'hip_fe': cylinder length reaches "
        r"0\.28224 m at q = -1\.2217 rad, 2\.76 mm below retracted_length",
    ),
    "stroke_beyond": (
        'stroke="0.080"',
        'stroke="0.0785"',
        r"cylinder length reaches 0\.36018 m at q = 0\.8727 rad, 0\.68 mm beyond",
    ),
    "volume_nonpositive": (
        'volume_rod="5.88e-6"',
        'volume_rod="4.0e-6"',
        r"chamber volume V2 \(rod\) = -8\.00\d+e-07 m\^3 at q = 0\.8727 rad "
        r"must be > 0; increase volume_rod",
    ),
    "unknown_end_effector": (
        'frame="foot"',
        'frame="toe"',
        r"<hydftc:end_effector>: attribute 'frame' = 'toe' is not a frame",
    ),
    "missing_end_effector": (
        '<hydftc:end_effector frame="foot"/>',
        "",
        r"needs exactly one <hydftc:end_effector",
    ),
    "unknown_attribute": (
        'flow_gain="4.65e-4"',
        'flow_gian="4.65e-4"',
        r"unknown attribute 'flow_gian'.*Did you mean 'flow_gain'",
    ),
    "unknown_child": (
        "<hydftc:valve ",
        "<hydftc:valves ",
        r"unknown child <hydftc:valves> for type 'cylinder'.*Did you mean 'valve'",
    ),
    "missing_child": ('<hydftc:leakage nominal="1e-15"/>', "", r"missing child <hydftc:leakage>"),
    "unknown_type": (
        'type="cylinder"',
        'type="cylindre"',
        r"attribute 'type' = 'cylindre' must be one of cylinder, rotary",
    ),
    "pivots_wrong_bodies": (  # both pins on the upper leg: no joint between them
        'base="hip_cylinder_base"',
        'base="knee_cylinder_base"',
        r"joint 'hip_fe' must lie on the chain between them \(joints there: none\)",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_EDITS))
def test_bad_annotation_rejected(tmp_path: Path, robots_dir: Path, case: str) -> None:
    old, new, match = BAD_EDITS[case]
    path = write_edited(tmp_path, robots_dir, old, new)
    with pytest.raises(ModelError, match=match) as info:
        load_robot(path)
    assert "\n" not in str(info.value)  # one-line messages
    assert isinstance(info.value, HydftcError) and isinstance(info.value, ValueError)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match=r"nope\.urdf: robot description not found"):
        load_robot(tmp_path / "nope.urdf")


def test_unactuated_joint(tmp_path: Path, robots_dir: Path) -> None:
    path = tmp_path / "hyq_leg.urdf"
    path.write_text(without_knee_actuator((robots_dir / "hyq_leg.urdf").read_text()))
    with pytest.raises(ModelError, match=r"hyq_leg\.urdf: joint 'knee_fe' is not actuated"):
        load_robot(path)


def test_unknown_element_under_robot(tmp_path: Path, robots_dir: Path) -> None:
    path = write_edited(tmp_path, robots_dir, "<hydftc:end_effector", "<hydftc:endeffector")
    with pytest.raises(ModelError, match=r"unknown element <hydftc:endeffector>.*end_effector"):
        load_robot(path)


def test_bad_rotary_annotation(tmp_path: Path, test_robots_dir: Path) -> None:
    text = (test_robots_dir / "planar3_rotary.urdf").read_text()
    path = tmp_path / "planar3_rotary.urdf"
    path.write_text(text.replace('displacement="2e-5"', 'displacement="-2e-5"'))
    with pytest.raises(ModelError, match=r"<hydftc:rotary> of actuator 'rotary3': attribute "
                       r"'displacement' = -2e-05 m\^3/rad must be > 0"):  # fmt: skip
        load_robot(path)
    path.write_text(text.replace('volume_cap="3e-5"', 'volume_cap="1e-5"'))
    with pytest.raises(ModelError, match=r"actuator 'rotary3' on joint 'j3': chamber volume V1"):
        load_robot(path)


# --------------------------------------------------------------------------- names
HOSTILE = "hip&lt;/script&gt;&lt;script&gt;document.title='PWNED'&lt;/script&gt;"  # as in XML
"""A name that would run script where a page inlines it raw, written with XML entities."""
HOSTILE_NAMES = {  # case -> (folder fixture, file, attribute as shipped, element in the message)
    "actuator": ("robots_dir", "hyq_leg.urdf", 'name="hip_cylinder"', "<hydftc:actuator>"),
    "joint": ("robots_dir", "hyq_leg.urdf", 'joint="hip_fe"', "<hydftc:actuator>"),
    "end_effector": ("robots_dir", "hyq_leg.urdf", 'frame="foot"', "<hydftc:end_effector>"),
    "pivot": ("robots_dir", "hyq_leg.urdf", 'rod="hip_cylinder_rod"',
              "<hydftc:pivots> of actuator 'hip_cylinder'"),
    "valve_group": ("test_robots_dir", "planar3_twin.urdf", 'valve="valve2"',
                    "<hydftc:actuator>"),
    "linkage": ("test_robots_dir", "planar3_machine.urdf", 'ground="rocker_pivot"',
                "<hydftc:linkage> of actuator"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE_NAMES))
def test_a_hostile_name_is_refused_in_one_line(
    tmp_path: Path, request: pytest.FixtureRequest, case: str
) -> None:
    folder, name, shipped, element = HOSTILE_NAMES[case]
    text = (request.getfixturevalue(folder) / name).read_text()
    attr = shipped.split("=")[0]
    assert shipped in text, shipped
    path = tmp_path / name
    path.write_text(text.replace(shipped, f'{attr}="{HOSTILE}"', 1))
    value = "hip</script><script>document.title='PWNED'</script>"
    with pytest.raises(ModelError) as info:
        load_robot(path)
    assert re.fullmatch(
        rf"{re.escape(name)}: {re.escape(element)}.*: attribute '{attr}' = "
        rf"{re.escape(repr(value))} is not a name; allowed characters: "
        r"A-Z a-z 0-9 _ \. - \(a letter or _ first\)", str(info.value)), str(info.value)


@pytest.mark.parametrize("name", ["hip cylinder", "hip&#10;cylinder", "1hip", "hip/cyl",
                                  "hip\u00e9"])
def test_a_name_outside_the_pattern_is_refused(
    tmp_path: Path, robots_dir: Path, name: str
) -> None:
    path = write_edited(tmp_path, robots_dir, 'name="hip_cylinder"', f'name="{name}"')
    with pytest.raises(ModelError, match=r"^hyq_leg\.urdf: <hydftc:actuator>: attribute "
                       r"'name' = '.*' is not a name; allowed characters: A-Z a-z") as info:
        load_robot(path)
    assert "\n" not in str(info.value)  # a newline in the name is shown as \n


@pytest.mark.parametrize("name", ["hip_cylinder.v2", "_hip", "Hip-1"])
def test_names_inside_the_pattern_load(tmp_path: Path, robots_dir: Path, name: str) -> None:
    assert re.fullmatch(NAME_PATTERN, name)
    path = write_edited(tmp_path, robots_dir, 'name="hip_cylinder"', f'name="{name}"')
    assert load_robot(path).valve_actuators[0].name == name


@pytest.mark.parametrize("path", sorted(
    [*(Path(__file__).parent.parent / "robots").glob("*.urdf"),
     *(Path(__file__).parent / "robots").glob("*.urdf")]), ids=lambda p: p.name)
def test_every_shipped_robot_has_names_inside_the_pattern(path: Path) -> None:
    robot = load_robot(path)
    for spec in robot.all_actuators:
        names = [spec.name, spec.joint, spec.base_frame, spec.rod_frame, spec.valve]
        if spec.linkage is not None:
            names += [spec.linkage.base, spec.linkage.ground, spec.linkage.output]
        for name in [*names, robot.end_effector]:
            assert name is None or re.fullmatch(NAME_PATTERN, name), name


# --------------------------------------------------------------------------- supply sensor
def test_a_supply_sensor_measures_every_port_of_its_supply(tmp_path: Path,
                                                          robots_dir: Path) -> None:
    from urdf_edits import with_supply_sensor

    robot = load_robot(with_supply_sensor(tmp_path, robots_dir))
    assert robot.supply_sensors == ("main",)
    assert robot.supply_sensed == (True, True)
    assert load_robot(robots_dir / "hyq_leg.urdf").supply_sensed == (False, False)


def test_a_supply_sensor_on_a_supply_the_robot_lacks_is_one_line(tmp_path: Path,
                                                                 robots_dir: Path) -> None:
    from urdf_edits import with_supply_sensor

    with pytest.raises(ModelError, match=r"^hyq_leg\.urdf: <hydftc:supply_sensor>: attribute "
                       r"'supply' = 'aux' must be a supply of the robot: main$"):
        load_robot(with_supply_sensor(tmp_path, robots_dir, "aux"))
    twice = write_edited(tmp_path, robots_dir, '<hydftc:end_effector frame="foot"/>',
                         '<hydftc:end_effector frame="foot"/><hydftc:supply_sensor '
                         'supply="main"/><hydftc:supply_sensor supply="main"/>')
    with pytest.raises(ModelError, match="supply 'main' has a supply sensor already"):
        load_robot(twice)
