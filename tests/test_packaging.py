"""Packaging: every subpackage listed, and the paper case run from an installed wheel."""

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())


def test_every_subpackage_is_listed_in_pyproject():
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "hydftc").rglob(
        "__init__.py") if "__pycache__" not in p.parts}
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    assert found <= listed, f"add {sorted(found - listed)} to [tool.setuptools] packages"
    mapped = PYPROJECT["tool"]["setuptools"]["package-dir"]
    for package, folder in mapped.items():
        assert package in listed and (REPO / folder).is_dir()


def test_notebooks_extra_has_jupyterlab():
    extras = PYPROJECT["project"]["optional-dependencies"]["notebooks"]
    assert any(e.startswith("jupyterlab") for e in extras)


@pytest.mark.slow
def test_paper_case_runs_from_a_wheel_in_a_clean_venv(tmp_path):
    """Build a wheel, install it in a new venv outside the repository, run the paper case.

    The venv sees this environment's packages through a .pth file (no download of the
    dependencies); hydftc itself comes from the wheel, which must carry the robots and configs.
    """
    wheels = tmp_path / "wheels"
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(REPO),
                            "-w", str(wheels)], capture_output=True, text=True, timeout=600)
    assert built.returncode == 0, built.stderr[-3000:]
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=300)
    python = venv / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()"
                              "['purelib'])"], capture_output=True, text=True, check=True)
    site = Path(purelib.stdout.strip())
    # this environment's site directories as processed here (cmeel's prefix included)
    outer = [p for p in sys.path if "site-packages" in p and Path(p).is_dir()]
    (site / "outer.pth").write_text("\n".join(outer) + "\n")
    installed = subprocess.run(
        [str(python), "-m", "pip", "install", "--no-index", "--no-deps", "-q", "--target",
         str(site), *map(str, wheels.glob("*.whl"))], capture_output=True, text=True,
        timeout=600)
    assert installed.returncode == 0, installed.stderr[-3000:]
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["HYDFTC_CACHE_DIR"] = str(tmp_path / "cache")
    where = subprocess.run([str(python), "-c", "import hydftc; print(hydftc.__file__)"],
                           capture_output=True, text=True, cwd=work, env=env, check=True)
    assert Path(where.stdout.strip()).is_relative_to(site), where.stdout
    run = subprocess.run(
        [str(python), "-m", "hydftc.cli", "run", "paper_tables", "--controller", "proposed",
         "--set", "simulation.duration=0.3", "--set", "metrics.healthy_window=[0.05, 0.15]",
         "--set", "metrics.faulty_window=[0.2, 0.3]"],
        capture_output=True, text=True, cwd=work, env=env, timeout=1200)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "Table 3. Maximum of the tracking errors [deg]" in run.stdout
    assert "real-time factor:" in run.stdout
