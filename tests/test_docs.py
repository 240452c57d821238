"""The documentation: the generated config-key page is up to date and names every schema key."""

import importlib.util
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _generator():
    spec = importlib.util.spec_from_file_location("gen_config_keys", DOCS / "gen_config_keys.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_config_key_page_is_up_to_date():
    gen = _generator()
    assert gen.PAGE.read_text(encoding="utf-8") == gen.render(), (
        "docs/guide/config-keys.md is stale: run python docs/gen_config_keys.py"
    )


def test_every_schema_key_is_on_the_page():
    gen = _generator()
    page = gen.PAGE.read_text(encoding="utf-8")
    keys = [key for key, _ in gen.schema_keys()]
    assert len(keys) > 50
    missing = [key for key in keys if f"`{key}`" not in page]
    assert not missing
    for name in gen.fault_types.names():
        assert f'`type = "{name}"`' in page


def test_every_controller_and_valve_setting_is_on_the_actuator_page():
    page = (DOCS / "guide" / "actuator-settings.md").read_text(encoding="utf-8")
    gen = _generator()
    missing = [key for key, _ in gen.schema_keys()
               if key.startswith(("controller.", "valve.")) and f"`{key}`" not in page]
    assert not missing


def test_every_annotation_element_and_attribute_is_in_the_urdf_guide():
    from hydftc.model import annotations

    page = (DOCS / "guide" / "urdf.md").read_text(encoding="utf-8")
    for element, attributes in annotations._SCHEMA.items():
        assert f"<hydftc:{element}" in page, element  # shown in an example
        for attribute in attributes:
            assert f"{attribute}=" in page, (element, attribute)
    for kind in ("cylinder", "rotary", "motor"):
        assert f'type="{kind}"' in page
    assert 'valve="boom_valve"' in page  # a valve group


def test_isolability_page_is_up_to_date():
    spec = importlib.util.spec_from_file_location("gen_isolability", DOCS / "gen_isolability.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert gen.PAGE.read_text(encoding="utf-8") == gen.render(), (
        "docs/isolability.md is stale: run python docs/gen_isolability.py"
    )
