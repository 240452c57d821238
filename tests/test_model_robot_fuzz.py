"""Property-based robustness of robot loading: mutated annotations, inertials and limits.

Each example changes one attribute of the leg URDF (a ``<hydftc:...>`` attribute, a
``<mass>``, ``<inertia>`` or inertial ``<origin>`` attribute, or a joint ``<limit>``) to a
nearby number, an edge-case numeral (``4_65e-4``, ``nan``, ``INF``, ``1e400``, ...) or text, or
deletes or duplicates an element. `load_robot` must accept the file or raise a HydftcError with
a one-line message, and nothing may reach the C-level stderr (urdfdom's lines). A few accepted
mutants of hydraulic values (runtime parameters of the cached kernels; a changed inertia or
pivot would compile new ones) are simulated for 0.05 s. The last test checks and prints the
counts (run with -s to see them).
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from fuzzing import FUZZ, PAPER_TABLES, SHORT, Tally, simulate_briefly
from hypothesis import given, settings
from hypothesis import strategies as st

from hydftc.core.errors import HydftcError
from hydftc.model import NAMESPACE, load_robot
from hydftc.model.urdfdom import capture_stderr
from hydftc.simulation.config import load_config

LEG = PAPER_TABLES.parent.parent / "robots" / "hyq_leg.urdf"
TALLY = Tally()
#: Mutated robot files generated.
EXAMPLES = 300
#: Accepted hydraulic mutants simulated for 0.05 s.
SIMULATIONS = 8
#: Annotation elements whose numbers are runtime parameters of the generated kernels.
RUNTIME = {"valve", "supply", "fluid", "leakage", "friction"}
EDGE_NUMERALS = ["4_65e-4", "nan", "NaN", "inf", "INF", "-INF", "1e400", "-1e400", "0", "-0",
                 "", " ", "abc", "0x10", "1,5", "1.5.2", "+1", ".5", "5.", "1e-400", "\u0661",
                 "1e", "--1", "1 2", "heavy"]

ET.register_namespace("hydftc", NAMESPACE)
ROOT = ET.parse(LEG).getroot()


def targets(root: ET.Element) -> list[tuple[int, str, str]]:
    """(element index in iter order, attribute, local tag) of every mutable attribute."""
    parents = {child: parent for parent in root.iter() for child in parent}
    found = []
    for index, elem in enumerate(root.iter()):
        tag = elem.tag.split("}")[-1]
        annotated = elem.tag.startswith("{" + NAMESPACE + "}")
        inertial = parents.get(elem) is not None and parents[elem].tag == "inertial"
        if annotated or inertial or tag == "limit":
            found.extend((index, attr, tag) for attr in elem.attrib)
    return found


TARGETS = targets(ROOT)
ELEMENTS = sorted({index for index, _, _ in TARGETS})


def nearby(raw: str) -> st.SearchStrategy:
    """The original number scaled by 0.5-2 (or shifted, for 0), as a numeral."""
    try:
        value = float(raw)
    except ValueError:
        return st.just(raw)
    scaled = st.floats(0.5, 2.0).map(lambda f: value * f if value else f - 1.0)
    return scaled.map(repr)


def mutate(data: st.DataObject) -> tuple[ET.Element, str]:
    """A mutated copy of the leg's tree and the local tag of what changed."""
    root = copy.deepcopy(ROOT)
    elems = list(root.iter())
    kind = data.draw(st.sampled_from(["nearby", "nearby", "numeral", "text", "drop_attribute",
                                      "drop_element", "duplicate_element"]))
    if kind in ("drop_element", "duplicate_element"):
        elem = elems[data.draw(st.sampled_from(ELEMENTS))]
        parent = next(p for p in root.iter() if elem in list(p))
        if kind == "drop_element":
            parent.remove(elem)
        else:
            parent.append(copy.deepcopy(elem))
        return root, elem.tag.split("}")[-1]
    index, attr, tag = data.draw(st.sampled_from(TARGETS))
    elem = elems[index]
    if kind == "drop_attribute":
        del elem.attrib[attr]
    elif kind == "nearby":
        elem.set(attr, data.draw(nearby(elem.get(attr))))
    elif kind == "numeral":
        elem.set(attr, data.draw(st.sampled_from(EDGE_NUMERALS)))
    else:
        elem.set(attr, data.draw(st.text(max_size=10)))
    return root, tag if kind == "nearby" else ""


@pytest.fixture(scope="module")
def work_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz_urdf")


@settings(FUZZ, max_examples=EXAMPLES)
@given(data=st.data())
def test_mutated_robot_loads_or_fails_in_one_line(work_dir: Path, data: st.DataObject) -> None:
    root, tag = mutate(data)
    path = work_dir / "hyq_leg.urdf"
    try:
        ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    except ValueError:  # text no XML file can hold (e.g. a NUL): not a robot file
        return
    TALLY.counts["generated"] += 1
    robot, error, stderr = capture_stderr(lambda: load_robot(path))
    assert stderr == "", stderr  # urdfdom's lines stay inside the ModelError
    if isinstance(error, HydftcError):
        TALLY.rejected(error)
        return
    if error is not None:
        TALLY.counts["other"] += 1
        raise error
    TALLY.counts["accepted"] += 1
    if tag in RUNTIME and TALLY.counts["simulated"] + TALLY.counts["sim_rejected"] < SIMULATIONS:
        config = load_config(PAPER_TABLES, {**SHORT, "robot.urdf": str(path)})
        simulate_briefly(config, "proposed", TALLY)


def test_zz_counts() -> None:
    """The whole module ran: no exception other than a one-line HydftcError."""
    if TALLY.counts["generated"] == 0:
        pytest.skip("run the whole module: the counts are those of its other tests")
    print("\n" + TALLY.report("robot files"))
    assert TALLY.counts["generated"] >= EXAMPLES * 0.9
    assert TALLY.counts["other"] == 0
    assert TALLY.counts["accepted"] > 0 and TALLY.counts["rejected"] > 0
    assert TALLY.counts["simulated"] > 0
