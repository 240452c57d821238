"""The ``hydftc task`` command (hydftc.cli.task): residuals printed, the table written."""

from pathlib import Path

import numpy as np
from command_line import run_main

TASK = str(Path(__file__).parent.parent / "configs" / "leg_swing_stance_task.toml")


def test_task_prints_the_residuals_and_writes_the_table(tmp_path):
    out_csv = tmp_path / "leg.csv"
    code, out, err = run_main(["task", TASK, "-o", str(out_csv)])
    assert code == 0, err
    assert "IK residual [m]: max " in out and "point  64  t =    3.200 s  residual" in out
    assert "knee_fe" in out and f"wrote {out_csv}" in out
    header = out_csv.read_text().splitlines()[0]
    assert header == "time,hip_fe,knee_fe"
    table = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    assert table.shape == (321, 3) and table[-1, 0] == 3.2


def test_an_unreachable_point_is_one_line_and_exit_2(tmp_path):
    (tmp_path / "p.csv").write_text("time,x,y,z\n0,0.1,0,-0.6\n0.5,0.1,0,-1.5\n")
    task = tmp_path / "t.toml"
    robot = Path(__file__).parent.parent / "robots" / "hyq_leg.urdf"
    task.write_text(f'[robot]\nurdf = "{robot}"\n[task]\nframe = "foot"\npath = "p.csv"\n'
                    "tolerance = 1e-4\n")
    code, out, err = run_main(["task", str(task)])
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "point 1 (t = 0.5 s)" in err and "tolerance 0.0001 m" in err
