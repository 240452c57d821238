"""Property-based robustness of configuration loading and of short runs (issue 13).

Over 1000 generated configurations, valid and invalid, including an override of every schema
field: `load_config` either accepts one or raises a HydftcError with a one-line message, never
another exception; a subset of the accepted ones (the first affordable one of each field, see
`fuzzing.MAX_PLANT_STEPS`) is simulated for 0.05 s with the same property. Damaged TOML text is
fuzzed the same way. The last test checks and prints the counts (run with -s to see them).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from fuzzing import FUZZ, ODD_VALUES, PAPER_TABLES, SHORT, Tally, affordable, shortened
from fuzzing import simulate_briefly as simulate_config
from hypothesis import given, settings
from hypothesis import strategies as st

from hydftc.core.errors import HydftcError
from hydftc.simulation.config import SCHEMA, Field, Tagged, load_config, split_key

TALLY = Tally()
#: Configurations generated per schema field (x the fields: over 1000 in all).
PER_FIELD = 17
#: Configurations with several fields overridden at once.
COMBINED = 120
#: Damaged TOML texts.
TEXTS = 80
#: Fields whose first affordable accepted configuration was simulated.
SIMULATED: set[str] = set()
CONTROLLERS = ("proposed", "bc2", "bca")
ACTUATORS = ("hip_cylinder", "knee_cylinder")
#: Finite stand-in for an unbounded side of a range (any larger float is as valid).
BIG = 1e12


def schema_fields(schema: Any = SCHEMA, prefix: str = "") -> list[tuple[str, Field]]:
    """(dotted key, Field) of every schema field; the fault table as faults[0]."""
    fields: list[tuple[str, Field]] = []
    for key, sub in schema.items():
        dotted = f"{prefix}.{key}" if prefix else key
        if isinstance(sub, Field):
            fields.append((dotted, sub))
        elif isinstance(sub, list):
            entry = sub[0]  # a fault entry: every field of every registered fault type
            entry = entry.all_fields() if isinstance(entry, Tagged) else entry
            fields.extend(schema_fields(entry, f"{dotted}[0]"))
        elif isinstance(sub, Tagged):  # the reference: the fields of its default kind
            kind = sub.schemas.schema(sub.default)
            fields.extend(schema_fields({k: v for k, v in kind.items() if k != sub.key},
                                        dotted))
        else:
            fields.extend(schema_fields(sub, dotted))
    return fields


FIELDS = schema_fields()
BASE_CONFIG = load_config(PAPER_TABLES, SHORT)


def number_in(field: Field, integer: bool = False) -> st.SearchStrategy:
    """Numbers inside the field's range (bounds included unless open)."""
    low = max(field.low, -BIG)
    high = min(field.high, BIG)
    if integer:
        return st.integers(math.ceil(low), math.floor(high))
    return st.floats(low, high, exclude_min=field.low_open, allow_nan=False, allow_infinity=False)


def number_outside(field: Field) -> st.SearchStrategy:
    """Numbers just outside the field's range, where it has one."""
    options = []
    if math.isfinite(field.low):
        options.append(st.just(field.low) if field.low_open else st.just(field.low - 1e-9))
        options.append(st.floats(-BIG, field.low, exclude_max=not field.low_open))
    if math.isfinite(field.high):
        options.append(st.floats(field.high, BIG, exclude_min=True))
    return st.one_of(options) if options else st.nothing()


def near(value: Any, field: Field) -> st.SearchStrategy:
    """The short scenario's value scaled by 0.5-2 (each list item), kept inside the range."""
    def scaled(x: float) -> st.SearchStrategy:
        return st.floats(0.5, 2.0).map(lambda f: min(max(x * f, field.low), field.high)).filter(
            lambda y: y > field.low or not field.low_open)

    if isinstance(value, list):
        return st.tuples(*(scaled(float(x)) for x in value)).map(list)
    return scaled(float(value))


def valid_value(field: Field, key: str) -> st.SearchStrategy:
    """Values the field accepts (a str without choices: the names the run knows, or any).

    Numbers are, half of the time, near the short scenario's value (most other values in a
    wide range are refused for another reason: a reference beyond the joint limits, a window
    beyond the duration), else anywhere in the range.
    """
    base = lookup(BASE_CONFIG, key)
    if field.kind in ("float", "floats") and isinstance(base, float | list) and base != []:
        return st.one_of(near(base, field), any_valid(field))
    return any_valid(field)


def any_valid(field: Field) -> st.SearchStrategy:
    """Any value the field's own check accepts."""
    if field.kind == "bool":
        return st.booleans()
    if field.kind == "str":
        return st.sampled_from(field.choices) if field.choices else st.sampled_from(ACTUATORS)
    if field.kind == "path":
        return st.just(str(PAPER_TABLES.parent.parent / "robots" / "hyq_leg.urdf"))
    if field.kind == "int":
        return number_in(field, integer=True)
    if field.kind == "float":
        return number_in(field)
    items = st.lists(number_in(field), min_size=field.length or 2, max_size=field.length or 2)
    return items if field.length is not None else st.one_of(number_in(field), items)


def invalid_value(field: Field) -> st.SearchStrategy:
    """Values of the wrong type, out of range, or names the run does not know."""
    options = [ODD_VALUES]
    if field.kind in ("float", "int", "floats"):
        options.append(number_outside(field))
        options.append(st.lists(number_outside(field), min_size=1, max_size=3))
    if field.kind == "floats":
        options.append(st.lists(number_in(field), min_size=3, max_size=5))  # not n = 2 joints
    if field.kind in ("str", "path"):
        options.append(st.text(max_size=12))
        options.append(st.sampled_from(["", "/", "/dev/null", "nope.urdf", "../configs"]))
    return st.one_of(options)


def override(field: Field, key: str) -> st.SearchStrategy:
    """A valid value two times out of three, an invalid one otherwise."""
    valid, invalid = valid_value(field, key), invalid_value(field)
    # flatmap: one_of would flatten the branches and draw mostly from the many invalid kinds
    return st.sampled_from((True, True, False)).flatmap(lambda ok: valid if ok else invalid)


def lookup(config: dict, key: str) -> Any:
    """config at a dotted key such as "faults[0].onset" (None where absent)."""
    node: Any = config
    for part in split_key(key):
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def unknown_key() -> st.SearchStrategy:
    """A key the schema does not have, under an existing section or at the top."""
    sections = sorted({key.split(".")[0].split("[")[0] for key, _ in FIELDS})
    name = st.from_regex(r"[a-z][a-z_]{0,10}", fullmatch=True)
    return st.tuples(st.sampled_from(["", *sections]), name).map(
        lambda p: f"{p[0]}.{p[1]}_x" if p[0] else f"{p[1]}_x")


def check_config(overrides: dict[str, Any], key: str | None, controller: str) -> None:
    """Load (and maybe simulate) one generated configuration; count its outcome."""
    TALLY.counts["generated"] += 1
    try:
        config = load_config(PAPER_TABLES, overrides)
    except HydftcError as err:
        TALLY.rejected(err)
        return
    except Exception:
        TALLY.counts["other"] += 1
        raise
    TALLY.counts["accepted"] += 1
    if key is None or key in SIMULATED:
        return
    short = shortened(config, PAPER_TABLES.parent)
    if short is None or not affordable(short):
        return
    SIMULATED.add(key)
    try:
        simulate_config(short, controller, TALLY)
    except Exception:
        TALLY.counts["other"] += 1
        raise


@pytest.mark.parametrize(("key", "field"), FIELDS, ids=[k for k, _ in FIELDS])
@settings(FUZZ, max_examples=PER_FIELD)
@given(data=st.data())
def test_one_field_overridden(key: str, field: Field, data: st.DataObject) -> None:
    value = data.draw(override(field, key), label=key)
    check_config({**SHORT, key: value}, key, data.draw(st.sampled_from(CONTROLLERS)))


@settings(FUZZ, max_examples=COMBINED)
@given(data=st.data())
def test_several_fields_and_unknown_keys(data: st.DataObject) -> None:
    chosen = data.draw(st.lists(st.sampled_from(FIELDS), min_size=2, max_size=5,
                                unique_by=lambda f: f[0]))
    overrides = dict(SHORT)
    for key, field in chosen:
        overrides[key] = data.draw(override(field, key), label=key)
    if data.draw(st.booleans()):
        overrides[data.draw(unknown_key())] = data.draw(ODD_VALUES)
    check_config(overrides, None, "proposed")


@pytest.fixture(scope="module")
def text_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz_text")


@settings(FUZZ, max_examples=TEXTS)
@given(cut=st.integers(0, 4000), junk=st.binary(min_size=1, max_size=12),
       mode=st.sampled_from(["insert", "replace", "truncate", "nest"]))
def test_damaged_toml_text(text_dir: Path, cut: int, junk: bytes, mode: str) -> None:
    original = PAPER_TABLES.read_bytes()
    cut = min(cut, len(original))
    if mode == "insert":
        data = original[:cut] + junk + original[cut:]
    elif mode == "replace":
        data = original[:cut] + junk + original[cut + len(junk):]
    elif mode == "truncate":
        data = original[:cut]
    else:  # a value nested hundreds to thousands deep
        depth = 100 + 40 * cut
        data = original + b"\n[extra]\nv = " + b"[" * depth + b"1" + b"]" * depth + b"\n"
    path = text_dir / "paper_tables.toml"
    path.write_bytes(data.replace(b"../robots/", str(PAPER_TABLES.parent.parent / "robots")
                                  .encode() + b"/"))
    check_config_file(path)


def check_config_file(path: Path) -> None:
    TALLY.counts["generated"] += 1
    try:
        load_config(path)
    except HydftcError as err:
        TALLY.rejected(err)
        return
    except Exception:
        TALLY.counts["other"] += 1
        raise
    TALLY.counts["accepted"] += 1


def test_zz_counts() -> None:
    """The whole module ran: over 1000 configurations, no other exception, every field."""
    if TALLY.counts["generated"] == 0:
        pytest.skip("run the whole module: the counts are those of its other tests")
    print("\n" + TALLY.report("configs"))
    assert TALLY.counts["generated"] >= 1000
    assert TALLY.counts["other"] == 0
    assert TALLY.counts["accepted"] > 0 and TALLY.counts["rejected"] > 0
    assert TALLY.counts["simulated"] > 0
