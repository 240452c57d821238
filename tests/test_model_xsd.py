"""Numbers in XML attributes read as ``xsd:double`` (`hydftc.model.xsd`)."""

import math
import xml.etree.ElementTree as ET

import pytest

from hydftc.model.xsd import xsd_double, xsd_doubles


@pytest.mark.parametrize(("raw", "value"), [
    ("0", 0.0), ("-0.04", -0.04), ("+1.5", 1.5), ("4.65e-4", 4.65e-4), ("1E3", 1000.0),
    (".5", 0.5), ("5.", 5.0), (" \t3.25\n\r", 3.25), ("1e400", math.inf),
    ("INF", math.inf), ("+INF", math.inf), ("-INF", -math.inf),
])
def test_xsd_double_lexical_forms(raw, value):
    assert xsd_double(raw) == value


def test_xsd_nan():
    value = xsd_double("NaN")
    assert value is not None and math.isnan(value)


@pytest.mark.parametrize("raw", [
    "4_65e-4",  # float() reads digit grouping
    "infinity", "inf", "nan", "Infinity",  # float() spellings XML does not have
    "\u0661\u0662",  # Arabic-Indic digits, which float() accepts
    "", " ", ".", "e3", "1e", "1.2.3", "0x10", "1,5", "1 2", "--1", "\u00a01",
])
def test_what_float_accepts_but_xml_does_not(raw):
    assert xsd_double(raw) is None


def test_xsd_doubles_lists():
    assert xsd_doubles("0 0 -0.04") == [0.0, 0.0, -0.04]
    assert xsd_doubles("  1\t2\n3 ") == [1.0, 2.0, 3.0]
    assert xsd_doubles("") == []
    assert xsd_doubles("0 nan 1") is None


def test_every_number_of_the_shipped_robots_is_an_xsd_double(robots_dir):
    """Every numeric attribute of the packaged URDFs reads, and reads as float() does."""
    checked = 0
    for path in sorted(robots_dir.glob("*.urdf")):
        for element in ET.parse(path).iter():
            for name in ("xyz", "rpy", "value", "lower", "upper", "ixx", "iyy", "izz"):
                raw = element.get(name)
                if raw is None:
                    continue
                values = xsd_doubles(raw)
                assert values == [float(item) for item in raw.split()], (path.name, name, raw)
                checked += 1
    assert checked > 100
