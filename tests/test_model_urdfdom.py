"""urdfdom's reasons go into one ModelError line; nothing reaches the C-level stderr."""

import os
from pathlib import Path

import pytest
from urdf_edits import write_edited

from hydftc.core.errors import ModelError
from hydftc.model import load_robot
from hydftc.model.urdfdom import Message, build_model, capture_stderr, parse_messages

HIP_LIMIT = '<limit lower="-1.2217304763960306" upper="0.8726646259971648" effort="200" ' \
            'velocity="12"/>'

URDFDOM_REJECTS = {
    "missing_limit": (HIP_LIMIT, "", r"Joint \[hip_fe\] is of type REVOLUTE but it does not "
                      r"specify limits; joint xml is not initialized correctly$"),
    "nan_origin": ('<origin xyz="0 0 -0.08" rpy="0 0 0"/>', '<origin xyz="0 0 nan" rpy="0 0 0"/>',
                   r"Unable to parse component \[nan\] to a double \(while parsing a vector "
                   r"value\); Malformed parent origin element for joint \[hip_fe\]"),
    "bad_axis": ('<axis xyz="0 1 0"/>', '<axis xyz="0 one 0"/>', r"one"),
}


@pytest.mark.parametrize("case", sorted(URDFDOM_REJECTS))
def test_urdfdom_reason_in_one_line(tmp_path: Path, robots_dir: Path, case: str, capfd) -> None:
    old, new, match = URDFDOM_REJECTS[case]
    with pytest.raises(ModelError, match=r"^hyq_leg\.urdf: urdfdom could not build the model: .*"
                       + match) as info:  # fmt: skip
        load_robot(write_edited(tmp_path, robots_dir, old, new))
    message = str(info.value)
    assert "\n" not in message and ".cpp" not in message and "at line" not in message
    assert capfd.readouterr().err == ""


def test_valid_file_builds_silently(robots_dir: Path, capfd, recwarn) -> None:
    assert build_model(robots_dir / "hyq_leg.urdf").nq == 2
    assert capfd.readouterr().err == "" and len(recwarn) == 0


def test_capture_restores_descriptor_2(capfd) -> None:
    def noisy() -> int:
        os.write(2, b"Error:   something\n         at line 3 in /src/x.cpp\n")
        return 7

    assert capture_stderr(noisy) == (7, None, "Error:   something\n         at line 3 in "
                                     "/src/x.cpp\n")
    os.write(2, b"after\n")
    assert capfd.readouterr().err == "after\n"

    def failing() -> None:
        raise ValueError("boom")

    result, error, text = capture_stderr(failing)
    assert result is None and isinstance(error, ValueError) and text == ""


def test_parse_messages_drops_source_locations() -> None:
    text = ("Error:   Failed to build tree: parent link [a] of joint [j] not found.  This is not "
            "valid.\n         at line 262 in /project/urdfdom/urdf_parser/src/model.cpp\n"
            "Warning: odd\nplain line\n")
    assert parse_messages(text) == [
        Message("Error", "Failed to build tree: parent link [a] of joint [j] not found.  This is "
                "not valid."),
        Message("Warning", "odd"), Message("", "plain line"),
    ]
