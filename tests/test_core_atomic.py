"""Atomic writes: the target appears whole or not at all."""

import pytest

from hydftc.core.atomic import atomic_target, save_figure_atomic, write_atomic


def test_atomic_write_leaves_no_temp_files(tmp_path):
    target = tmp_path / "docs" / "reproduction.md"
    write_atomic(target, "first\n")
    write_atomic(target, "second\n")
    assert target.read_text() == "second\n"
    assert [p.name for p in target.parent.iterdir()] == ["reproduction.md"]


def test_atomic_write_failure_keeps_old_file(tmp_path):
    target = tmp_path / "out.md"
    write_atomic(target, "old\n")
    with pytest.raises(TypeError):
        write_atomic(target, None)  # type: ignore[arg-type]
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.md"]


def test_atomic_target_removes_temp_file_on_error(tmp_path):
    target = tmp_path / "record.bin"
    target.write_bytes(b"previous")
    with pytest.raises(RuntimeError), atomic_target(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("crash mid-write")
    assert target.read_bytes() == b"previous"
    assert [p.name for p in tmp_path.iterdir()] == ["record.bin"]


def test_figure_is_saved_whole_or_not_at_all(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    target = tmp_path / "fig.png"
    assert save_figure_atomic(fig, target, 50) == target
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = target.read_bytes()
    ax.set_title("$\\unknowncommand$")  # mathtext fails while drawing, i.e. mid-save
    with pytest.raises(ValueError):
        save_figure_atomic(fig, target, 50)
    plt.close(fig)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]  # no temporary file left
