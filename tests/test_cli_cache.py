"""The ``hydftc cache`` command (hydftc.cli.cache): the generated-kernel cache."""

from command_line import run_main


def test_cache_shows_and_clears_the_generated_kernels(
    tmp_path, monkeypatch, leg, quiet_disturbances
):
    from hydftc.actuators import actuator_arrays
    from hydftc.compiler.cfuncs import CACHE_ENV
    from hydftc.plant import build_plant, compile_plant

    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    code, out, _ = run_main(["cache"])
    assert code == 0 and "0 generated kernels" in out
    compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg)))
    code, out, _ = run_main(["cache"])
    assert code == 0 and f"{tmp_path / 'kernels'}: 2 generated kernels" in out
    code, out, _ = run_main(["cache", "--clear"])
    assert code == 0 and out.startswith("removed ")
    assert not list((tmp_path / "kernels").glob("*.py"))
