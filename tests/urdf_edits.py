"""Edited copies of the leg URDF for error-path tests (importable: tests/ is on sys.path)."""

from pathlib import Path


def write_edited(tmp_path: Path, robots_dir: Path, old: str, new: str) -> Path:
    """The leg URDF with the first occurrence of ``old`` replaced by ``new``."""
    text = (robots_dir / "hyq_leg.urdf").read_text()
    assert old in text, old
    path = tmp_path / "hyq_leg.urdf"
    path.write_text(text.replace(old, new, 1))
    return path


END_EFFECTOR = '<hydftc:end_effector frame="foot"/>'


def with_supply_sensor(tmp_path: Path, robots_dir: Path, supply: str = "main") -> Path:
    """The leg URDF with a supply-pressure sensor on `supply`."""
    return write_edited(tmp_path, robots_dir, END_EFFECTOR,
                        f'{END_EFFECTOR}\n  <hydftc:supply_sensor supply="{supply}"/>')
