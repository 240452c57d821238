"""Study files: validation with "did you mean", exact expansion, reproducible draws and ids."""

import shutil
from pathlib import Path

import pytest

from hydftc import cli
from hydftc.core.errors import ConfigError
from hydftc.studies.sweep.study import check_key, load_study

REPO = Path(__file__).parent.parent
SMOKE = REPO / "configs" / "sweep_smoke.toml"
BASE = (REPO / "configs" / "paper_tables.toml").as_posix()


def study_file(tmp_path: Path, body: str, seed: int = 3, head: str = "") -> Path:
    path = tmp_path / f"study_{seed}.toml"
    path.write_text(f'[study]\nbase = "{BASE}"\nseed = {seed}\n{head}\n{body}')
    return path


GRID_RANGE_RANDOM = """
[[axis]]
key = "controller"
values = ["proposed", "bc2"]
[[axis]]
key = "noise.position_std"
range = {start = 0.0, stop = 2e-4, num = 3}
[[axis]]
key = "controller.detection_threshold"
random = {distribution = "loguniform", low = 1e4, high = 1e5, count = 4}
"""


def test_grid_range_random_expansion_is_exact(tmp_path):
    runs = load_study(study_file(tmp_path, GRID_RANGE_RANDOM)).expand()
    assert len(runs) == 2 * 3 * 4
    assert [r.index for r in runs] == list(range(24))
    assert len({r.id for r in runs}) == 24
    stds = sorted({r.values["noise.position_std"] for r in runs})
    assert stds == pytest.approx([0.0, 1e-4, 2e-4], abs=1e-18)
    thresholds = sorted({r.values["controller.detection_threshold"] for r in runs})
    assert len(thresholds) == 4 and all(1e4 <= t <= 1e5 for t in thresholds)
    # last axis varies fastest; every combination appears once
    assert [r.controller for r in runs[:12]] == ["proposed"] * 12
    combos = {(r.controller, r.values["noise.position_std"],
               r.values["controller.detection_threshold"]) for r in runs}
    assert len(combos) == 24
    run = runs[5]
    assert run.config["noise"]["position_std"] == run.values["noise.position_std"]
    assert run.config["controller"]["detection_threshold"] == pytest.approx(
        run.values["controller.detection_threshold"])


def test_same_seed_same_draws_and_ids_other_seed_other_draws(tmp_path):
    a = load_study(study_file(tmp_path, GRID_RANGE_RANDOM, seed=3)).expand()
    b = load_study(study_file(tmp_path / ".." / tmp_path.name, GRID_RANGE_RANDOM, seed=3)).expand()
    c = load_study(study_file(tmp_path, GRID_RANGE_RANDOM, seed=4)).expand()
    assert [r.id for r in a] == [r.id for r in b]
    assert [r.values for r in a] == [r.values for r in b]
    key = "controller.detection_threshold"
    assert {r.values[key] for r in a}.isdisjoint({r.values[key] for r in c})
    assert {r.id for r in a}.isdisjoint({r.id for r in c})


def test_ids_do_not_depend_on_the_checkout_location(tmp_path):
    ids = [r.id for r in load_study(SMOKE).expand()]
    copy = tmp_path / "configs"
    copy.mkdir()
    (copy / "sweep_smoke.toml").write_text(SMOKE.read_text())
    (copy / "paper_tables.toml").write_text((REPO / "configs" / "paper_tables.toml").read_text())
    shutil.copytree(REPO / "robots", tmp_path / "robots")
    assert [r.id for r in load_study(copy / "sweep_smoke.toml").expand()] == ids


def test_zipped_group_and_integer_field(tmp_path):
    body = """
[[axis]]
key = "faults[0].final"
group = "f"
values = [0.0, 1e-9, 1e-9]
[[axis]]
key = "faults[0].profile"
group = "f"
values = ["step", "step", "ramp"]
[[axis]]
key = "noise.seed"
random = {distribution = "uniform", low = 0, high = 1000, count = 2}
"""
    runs = load_study(study_file(tmp_path, body)).expand()
    assert len(runs) == 3 * 2
    pairs = [(r.values["faults[0].final"], r.values["faults[0].profile"]) for r in runs[::2]]
    assert pairs == [(0.0, "step"), (1e-9, "step"), (1e-9, "ramp")]
    assert all(isinstance(r.values["noise.seed"], int) for r in runs)
    assert runs[0].config["faults"][0]["profile"] == "step"


def test_smoke_study():
    study = load_study(SMOKE)
    runs = study.expand()
    assert len(runs) == 4
    assert {r.controller for r in runs} == {"proposed", "bc2"}
    assert all(r.error is None and r.config["simulation"]["duration"] == 0.4 for r in runs)


def test_invalid_combination_is_kept_with_its_error(tmp_path):
    body = """
[[axis]]
key = "simulation.plant_step"
values = [5e-5, 5e-4]
"""
    runs = load_study(study_file(tmp_path, body)).expand()
    assert runs[0].error is None
    assert runs[1].config is None
    assert "plant_step = 0.0005 s must not exceed" in runs[1].error


@pytest.mark.parametrize(("head", "body", "pattern"), [
    ("bace = 'x.toml'", "", r"unknown key study.bace; .*did you mean 'base'\?"),
    ("", "[[axes]]\nkey = 'controller'", r"unknown key axes; .*did you mean 'axis'\?"),
    ("", "[[axis]]\nkey = 'controller.detection_treshold'\nvalues = [1.0]",
     r"unknown key 'detection_treshold'; .*did you mean 'detection_threshold'\?"),
    ("", "[[axis]]\nkey = 'noise.position_std'\nvaleus = [1.0]",
     r"unknown key axis\[0\].valeus; .*did you mean 'values'\?"),
    ("", "[[axis]]\nkey = 'noise.seed'\nrandom = {distribution = 'normal', low = 0, high = 1, "
         "count = 1}", r"distribution = 'normal'; allowed: uniform, loguniform"),
    ("", "[[axis]]\nkey = 'noise.seed'\nrange = {start = 0, stop = 1, nun = 2}",
     r"unknown key .*range.nun; .*did you mean 'num'\?"),
    ("", "[[axis]]\nkey = 'controller'\nvalues = ['bc3']", r"Did you mean 'bc2'\?"),
    ("", "[overrides]\n'simulation.durration' = 1.0",
     r"unknown key 'durration'; .*did you mean 'duration'\?"),
    ("", "[overrides]\n'simulation.duration' = -1.0", r"simulation.duration = -1.0 s is out"),
    ("", "[[axis]]\nkey = 'noise.seed'\nvalues = [1, 1]", r"value 1 appears twice"),
    ("", "[[axis]]\nkey = 'noise.seed'\nvalues = [1]\n[[axis]]\nkey = 'noise.seed'\n"
         "values = [2]", r"axis key 'noise.seed' appears 2 times"),
    ("", "[[axis]]\nkey = 'noise.seed'\ngroup = 'g'\nvalues = [1, 2]\n[[axis]]\n"
         "key = 'noise.position_std'\ngroup = 'g'\nvalues = [0.0]",
     r"group 'g' are zipped and need the same number of values"),
    ("", "[[axis]]\nkey = 'noise.seed'", r"exactly one of values, range, random; got none"),
])
def test_study_errors(tmp_path, head, body, pattern):
    with pytest.raises(ConfigError, match=pattern):
        load_study(study_file(tmp_path, body, head=head))


def test_check_key():
    assert check_key("faults[0].final").unit == "m^3/(s sqrt(Pa))"
    assert check_key("faults[1]") is None
    with pytest.raises(ConfigError, match="needs a list index first"):
        check_key("faults.final")


def test_dry_run_lists_runs(capsys):
    assert cli.main(["sweep", str(SMOKE), "--dry-run"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "smoke: 4 runs"
    assert len(out) == 5
    ids = [r.id for r in load_study(SMOKE).expand()]
    assert [line.split()[0] for line in out[1:]] == ids
    assert "controller=proposed faults[0].final=1.5e-09" in out[2]


def test_sweep_without_out_is_a_usage_error(capsys):
    assert cli.main(["sweep", str(SMOKE)]) == 2
    assert "--out DIR is required" in capsys.readouterr().err


def test_non_utf8_and_deep_study_files_are_one_line(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(f'[study]\nbase = "{BASE}"\ndescription = "\xe9"\n'.encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1\.toml: study is not UTF-8 text \(byte 0xe9"):
        load_study(path)
    deep = study_file(tmp_path, "[overrides." + ".".join(["a"] * 3000) + "]\nx = 1\n")
    with pytest.raises(ConfigError, match=r"study_3\.toml: overrides\.a\.a.* is nested 33 levels "
                       r"deep; hydftc files nest at most 32 levels"):
        load_study(deep)


def test_non_utf8_base_names_the_study_field(tmp_path):
    base = tmp_path / "base.toml"
    base.write_bytes(b"# \xff\n")
    path = tmp_path / "study.toml"
    path.write_text('[study]\nbase = "base.toml"\n')
    with pytest.raises(ConfigError, match=r"study\.toml: study\.base = 'base\.toml': "
                       r"\S*base\.toml: configuration is not UTF-8 text \(byte 0xff at offset 2\)"):
        load_study(path)


def test_invalid_run_names_the_study_file_and_run(tmp_path):
    body = "[[axis]]\nkey = \"simulation.plant_step\"\nvalues = [5e-5, 5e-4]\n"
    runs = load_study(study_file(tmp_path, body)).expand()
    assert runs[1].error.startswith("study_3.toml: run 1 (paper_tables.toml with the overrides "
                                    "and this run's values): simulation.plant_step = 0.0005 s")
