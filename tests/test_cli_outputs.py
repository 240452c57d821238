"""The console script's outputs are checked before any simulation, whatever the command."""

import pytest
from command_line import CONFIG, TINY, assert_one_line_error, run_main

from hydftc.studies import comparison


@pytest.fixture
def no_simulation(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("simulated before checking the outputs")

    monkeypatch.setattr(comparison, "run_all", refuse)
    monkeypatch.setattr(comparison, "run_controller", refuse)


@pytest.mark.parametrize(("argv", "match"), [
    (["compare", CONFIG, "--out", "{file}/records"], "records: cannot write in"),
    (["run", CONFIG, "--controller", "bc2", "--out", "{file}"], "file: is not a directory"),
    (["run", CONFIG, "--controller", "bc2", "--json", "{dir}"], "is a directory; give the path"),
    (["compare", CONFIG, "--json", "{file}/x.json"], "x.json: cannot write: Not a directory"),
    (["figures", CONFIG, "--out", "{file}"], "file: is not a directory"),
    (["reproduce", CONFIG, "--out", "{dir}"], "is a directory; give the path"),
])
def test_unwritable_outputs_fail_before_the_simulation(tmp_path, no_simulation, argv, match):
    (tmp_path / "file").write_text("")
    (tmp_path / "dir").mkdir()
    argv = [a.format(file=tmp_path / "file", dir=tmp_path / "dir") for a in argv]
    assert_one_line_error(*run_main([*argv, *TINY]), 2, match)
