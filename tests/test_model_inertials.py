"""Every <inertial> of a URDF is checked by hydftc: finite, mass > 0, a physical inertia."""

from pathlib import Path

import numpy as np
import pytest
from urdf_edits import write_edited

from hydftc.core.errors import ModelError
from hydftc.model import load_robot
from hydftc.model.inertials import TRIANGLE_RTOL, check_inertial

HIP_MASS = '<mass value="2.48"/>'
HIP_INERTIA = '<inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>'
THIGH_IZZ = 'izz="0.000354"'

BAD_INERTIALS = {
    "nan_mass": (HIP_MASS, '<mass value="nan"/>', r"link 'hip_assembly' <inertial> <mass>: "
                 r"attribute 'value' = 'nan' must be a finite decimal number \(xsd:double\) "
                 r"\[kg\]"),
    "xsd_nan_mass": (HIP_MASS, '<mass value="NaN"/>', r"'value' = 'NaN' must be a finite"),
    "word_mass": (HIP_MASS, '<mass value="heavy"/>', r"'value' = 'heavy' must be a finite"),
    "inf_moment": ('ixx="0.004"', 'ixx="inf"', r"<inertia>: attribute 'ixx' = 'inf' must be"),
    "overflow_moment": ('ixx="0.004"', 'ixx="1e400"', r"attribute 'ixx' = '1e400' must be"),
    "grouped_digits": (HIP_MASS, '<mass value="2_48"/>', r"'value' = '2_48' must be a finite"),
    "negative_mass": (HIP_MASS, '<mass value="-2.48"/>', r"'value' = -2.48 kg must be > 0"),
    "zero_mass_zero_inertia": (
        HIP_MASS + "\n      " + HIP_INERTIA,
        '<mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>',
        r"'value' = 0.0 kg must be > 0 \(a link without mass has no <inertial>\)",
    ),
    "negative_moment": ('ixx="0.004"', 'ixx="-0.004"', r"principal moments \[-0.004, 0.004, "
                        r"0.004\] kg m\^2 must all be > 0"),
    "not_positive_definite": (
        'ixy="0" ixz="0" iyy="0.0704"', 'ixy="0.1" ixz="0" iyy="0.0704"',
        r"link 'upper_leg' <inertial> <inertia>: principal moments \[-0.0296, 0.000354, "
        r"0.1704\] kg m\^2 must all be > 0",
    ),
    "point_mass": (HIP_INERTIA, HIP_INERTIA.replace("0.004", "0"), r"must all be > 0"),
    "triangle": (THIGH_IZZ, 'izz="0.2"', r"principal moments \[0.0704, 0.0704, 0.2\] kg m\^2 "
                 r"violate the triangle inequality I1 \+ I2 >= I3 \(0.1408 < 0.2\)"),
    "missing_moment": (' iyz="0" izz="0.004"', ' izz="0.004"', r"<inertia>: missing attribute "
                       r"'iyz' \[kg m\^2\]"),
    "missing_mass": (HIP_MASS, "", r"hip_assembly' <inertial>: needs exactly one <mass>, found 0"),
    "two_inertias": (HIP_INERTIA, HIP_INERTIA * 2, r"needs exactly one <inertia>, found 2"),
    "nan_com": ('<origin xyz="0 0 -0.04" rpy="0 0 0"/>', '<origin xyz="0 0 nan" rpy="0 0 0"/>',
                r"<inertial> <origin>: attribute 'xyz' = '0 0 nan' must be three finite decimal "
                r"numbers \(xsd:double\) \[m\]"),
    "short_com": ('<origin xyz="0 0 -0.04" rpy="0 0 0"/>', '<origin xyz="0 0" rpy="0 0 0"/>',
                  r"attribute 'xyz' = '0 0' must be three"),
    "two_inertials": ("    </inertial>", "    </inertial>\n    <inertial><mass value='1'/>"
                      "</inertial>", r"link 'hip_assembly': 2 <inertial> elements; allowed: one"),
}


@pytest.mark.parametrize("case", sorted(BAD_INERTIALS))
def test_bad_inertial_rejected(tmp_path: Path, robots_dir: Path, case: str) -> None:
    old, new, match = BAD_INERTIALS[case]
    with pytest.raises(ModelError, match=r"^hyq_leg\.urdf: .*" + match) as info:
        load_robot(write_edited(tmp_path, robots_dir, old, new))
    assert "\n" not in str(info.value)


def inertial(moments: str) -> object:
    import xml.etree.ElementTree as ET

    return ET.fromstring(f'<inertial><mass value="1"/><inertia {moments}/></inertial>')


def test_triangle_inequality_edge_is_accepted_within_rounding() -> None:
    """A thin plate has Izz = Ixx + Iyy exactly; rounding below the slack is accepted."""
    check_inertial(inertial('ixx="0.25" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.75"'), "plate")
    izz = 0.75 * (1.0 + 0.5 * TRIANGLE_RTOL)
    check_inertial(inertial(f'ixx="0.25" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="{izz!r}"'), "p")
    izz = 0.75 * (1.0 + 4.0 * TRIANGLE_RTOL)
    with pytest.raises(ModelError, match="^p <inertia>: principal moments .* violate"):
        check_inertial(inertial(f'ixx="0.25" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="{izz!r}"'),
                       "p")


def test_rotated_inertia_is_checked_by_its_principal_moments() -> None:
    """Off-diagonal terms: a rotated box is accepted, the rotated bad triangle rejected."""
    rng = np.random.default_rng(3)
    rot, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # (3, 3) orthonormal
    for principal, ok in (([1.0, 2.0, 2.5], True), ([1.0, 1.0, 2.5], False)):
        m = (rot @ np.diag(principal) @ rot.T).tolist()
        attrs = (f'ixx="{m[0][0]!r}" ixy="{m[0][1]!r}" ixz="{m[0][2]!r}" iyy="{m[1][1]!r}" '
                 f'iyz="{m[1][2]!r}" izz="{m[2][2]!r}"')
        if ok:
            check_inertial(inertial(attrs), "box")
        else:
            with pytest.raises(ModelError, match="triangle inequality"):
                check_inertial(inertial(attrs), "box")


def test_link_without_inertial_under_a_joint_is_rejected(tmp_path: Path, robots_dir: Path) -> None:
    text = (robots_dir / "hyq_leg.urdf").read_text()
    start = text.index("<inertial>", text.index('<link name="lower_leg">'))
    end = text.index("</inertial>", start) + len("</inertial>")
    path = tmp_path / "hyq_leg.urdf"
    path.write_text(text[:start] + text[end:])
    with pytest.raises(ModelError, match=r"^hyq_leg\.urdf: joint 'knee_fe' moves no inertia "
                       r"\(M\[1,1\] = 0\); a link after it needs an <inertial>$"):
        load_robot(path)
