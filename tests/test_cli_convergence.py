"""The ``hydftc convergence`` command (hydftc.cli.convergence): outputs checked first."""

import json

import numpy as np
import pytest
from command_line import CONFIG, assert_one_line_error, run_main

from hydftc.cli import convergence


def test_unwritable_outputs_fail_before_the_study(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("ran the study before checking the outputs")

    monkeypatch.setattr(convergence, "run_study", refuse)
    (tmp_path / "file").write_text("")
    argv = ["convergence", CONFIG, "--out", str(tmp_path / "file" / "c.md"),
            "--json", str(tmp_path / "c.json")]
    assert_one_line_error(*run_main(argv), 2, "c.md: cannot write")


def test_numpy_scalars_are_written_as_json_numbers():
    text = json.dumps({"x": np.float64(0.5), "n": np.int64(3)}, default=convergence._json_default)
    assert json.loads(text) == {"x": 0.5, "n": 3}
    with pytest.raises(TypeError, match="not JSON serialisable: object"):
        convergence._json_default(object())
