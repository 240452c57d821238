"""The links and joints of a URDF must form one tree; errors name the link."""

from pathlib import Path

import pytest
from urdf_edits import write_edited

from hydftc.core.errors import ModelError
from hydftc.model import load_robot

HIP_PARENT = '<parent link="hip_assembly"/>\n    <child link="upper_leg"/>'
PIN_PARENT = '<parent link="upper_leg"/>\n    <child link="hip_cylinder_rod"/>'

BAD_TREES = {
    "pin_on_missing_link": (
        PIN_PARENT, PIN_PARENT.replace('"upper_leg"', '"upper_legg"'),
        r"joint 'hip_cylinder_rod_joint': <parent link='upper_legg'> names no <link> of the "
        r"file\. Did you mean 'upper_leg'\?$",
    ),
    "missing_child_link": ('<child link="foot"/>', '<child link="toe"/>',
                           r"joint 'foot_joint': <child link='toe'> names no <link>"),
    "no_parent_element": ('<parent link="lower_leg"/>', "",
                          r"joint 'foot_joint': needs exactly one <parent link=...>, found 0"),
    "loop": (HIP_PARENT, HIP_PARENT.replace("hip_assembly", "lower_leg"),
             r"links upper_leg, lower_leg, foot, hip_cylinder_rod, knee_cylinder_base, "
             r"knee_cylinder_rod are not connected to the root link 'hip_assembly'"),
    "two_parents": ('<child link="hip_cylinder_base"/>', '<child link="upper_leg"/>',
                    r"joint 'hip_cylinder_base_joint': link 'upper_leg' is already the child of "
                    r"link 'hip_assembly'"),
    "duplicate_link": ('<link name="foot">', '<link name="upper_leg">',
                       r"link name 'upper_leg' is used more than once"),
    "two_roots": ('<link name="foot">', '<link name="stray"/>\n  <link name="foot">',
                  r"the links must form one tree with one root link; roots: hip_assembly, stray$"),
}


@pytest.mark.parametrize("case", sorted(BAD_TREES))
def test_bad_tree_rejected(tmp_path: Path, robots_dir: Path, case: str, capfd) -> None:
    old, new, match = BAD_TREES[case]
    with pytest.raises(ModelError, match=r"^hyq_leg\.urdf: " + match) as info:
        load_robot(write_edited(tmp_path, robots_dir, old, new))
    assert "\n" not in str(info.value)
    assert capfd.readouterr().err == ""
