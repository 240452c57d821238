"""Shipped robots and configs found by name (`hydftc.core.resources`)."""

from pathlib import Path

import pytest

from hydftc.core.errors import ConfigError, ModelError
from hydftc.core.resources import CONFIGS, ROBOTS, data_directory, is_name, resolve, shipped

REPO = Path(__file__).resolve().parents[1]


def test_shipped_names_are_the_checkouts_files():
    for kind in (ROBOTS, CONFIGS):
        folder = data_directory(kind)
        assert folder.is_dir()
        assert shipped(kind) == sorted(p.stem for p in folder.glob(f"*{kind.suffix}"))
    assert "hyq_leg" in shipped(ROBOTS) and "paper_tables" in shipped(CONFIGS)


def test_a_bare_name_resolves_to_the_shipped_file():
    path = resolve(ROBOTS, "hyq_leg", ModelError)
    assert path.name == "hyq_leg.urdf" and path.is_file()
    assert resolve(CONFIGS, "paper_tables", ConfigError).name == "paper_tables.toml"


@pytest.mark.parametrize("text", ["robots/hyq_leg.urdf", "hyq_leg.urdf", "/no/such/file",
                                  Path("x") / "y"])
def test_anything_else_is_a_path(text):
    assert not is_name(text)
    assert resolve(ROBOTS, text, ModelError) == Path(text)


def test_an_existing_file_is_a_path_even_without_a_suffix(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "hyq_leg").write_text("")
    assert not is_name("hyq_leg")
    assert resolve(ROBOTS, "hyq_leg", ModelError) == Path("hyq_leg")


def test_an_unknown_name_lists_the_shipped_ones_in_the_given_error():
    with pytest.raises(ModelError, match=r"^'hyq_legg' is neither a file nor a shipped robot; "
                                         r"shipped: .*hyq_leg.* \(or give a path to a \.urdf "
                                         r"file\)$"):
        resolve(ROBOTS, "hyq_legg", ModelError)
    with pytest.raises(ConfigError, match="shipped config; shipped: .*paper_tables"):
        resolve(CONFIGS, "nope", ConfigError)
