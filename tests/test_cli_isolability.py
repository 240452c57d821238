"""The ``hydftc isolability`` command (hydftc.cli.isolability)."""

from hydftc.cli import main


def test_the_table_of_a_shipped_robot_with_a_config(capsys, tmp_path):
    assert main(["isolability", "hyq_leg", "--config", "paper_tables"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Robot `hyq_leg` (hyq_leg.urdf)")
    assert "| knee_cylinder | valve_gain_loss knee_cylinder | yes |" in out
    target = tmp_path / "table.md"
    assert main(["isolability", "hyq_leg", "--unknown-load", "--out", str(target)]) == 0
    assert "load unknown (no r_F)" in target.read_text()


def test_a_robot_config_mismatch_and_an_unknown_robot_fail_in_one_line(capsys):
    assert main(["isolability", "hyq_leg", "--config", "excavator"]) == 2
    assert "its robot is excavator.urdf, not hyq_leg.urdf" in capsys.readouterr().err
    assert main(["isolability", "hyq_legs"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hydftc: error: 'hyq_legs' is neither a file nor a shipped robot")
