"""Helpers of the command-line tests (importable: pytest puts tests/ on sys.path)."""

import contextlib
import io
from pathlib import Path

from hydftc import cli

REPO = Path(__file__).parent.parent
CONFIG = str(REPO / "configs" / "paper_tables.toml")
# A 0.3 s scenario with both windows, both fault onsets and their detection inside it.
TINY = [
    "--set", "simulation.duration=0.3",
    "--set", "metrics.healthy_window=[0.05, 0.1]",
    "--set", "metrics.faulty_window=[0.2, 0.3]",
    "--set", "metrics.transient_window=0.05",
    "--set", "controller.detection_ignore_until=0.05",
    "--set", 'faults=[{actuator="hip_cylinder", onset=0.1, final=1.5e-9},'
             ' {actuator="knee_cylinder", onset=0.15, final=0.7e-9}]',
]


def run_main(argv):
    """main(argv) with stdout / stderr captured: (code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def assert_one_line_error(code, out, err, expected_code, match):
    """The command failed with `expected_code` and one ``hydftc: error:`` line naming `match`."""
    assert code == expected_code
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("hydftc: error: ")
    assert match in lines[0]
    assert "Traceback" not in err + out
