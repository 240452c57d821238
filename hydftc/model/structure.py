"""The kinematic structure of a URDF, checked from the XML before urdfdom reads it.

urdfdom names a missing link only on stderr and accepts a loop of joints detached from the root
(its links then vanish from the model without a word). Here, from the ``<link>`` and ``<joint>``
elements under ``<robot>``:

* every link has a unique, non-empty name;
* every joint's ``<parent link>`` and ``<child link>`` name a link of the file;
* no link is the child of two joints;
* exactly one link is no joint's child (the root), and every link is reached from it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Collection

from hydftc.core.errors import ModelError
from hydftc.model.annotations import _nearest


def check_structure(root: ET.Element, source: str) -> None:
    """Check that the links and joints of a URDF form one tree.

    Args:
        root: The ``<robot>`` element.
        source: File name used in error messages.

    Raises:
        ModelError: On a duplicated or missing link name, a joint naming a link that does not
            exist, a link with two parent joints, several roots or a loop of joints.
    """
    links = _link_names(root, source)
    parent_of: dict[str, str] = {}  # child link -> parent link
    children: dict[str, list[str]] = {name: [] for name in links}
    for joint in root.findall("joint"):
        name = joint.get("name", "?")
        parent, child = (_end(joint, tag, links, f"{source}: joint '{name}'")
                         for tag in ("parent", "child"))  # fmt: skip
        if child in parent_of:
            raise ModelError(f"{source}: joint '{name}': link '{child}' is already the child of "
                             f"link '{parent_of[child]}'; a link has at most one parent joint")
        parent_of[child] = parent
        children[parent].append(child)
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        shown = ", ".join(roots) if roots else "none (every link has a parent: a loop)"
        raise ModelError(f"{source}: the links must form one tree with one root link; roots: "
                         f"{shown}")
    reached = _reach(roots[0], children)
    lost = [name for name in links if name not in reached]
    if lost:
        raise ModelError(f"{source}: links {', '.join(lost)} are not connected to the root link "
                         f"'{roots[0]}' (their joints form a loop)")


def _link_names(root: ET.Element, source: str) -> list[str]:
    """Names of the links, in file order, each unique and non-empty."""
    names: list[str] = []
    for link in root.findall("link"):
        name = (link.get("name") or "").strip()
        if not name:
            raise ModelError(f"{source}: a <link> has no name")
        if name in names:
            raise ModelError(f"{source}: link name '{name}' is used more than once")
        names.append(name)
    return names


def _end(joint: ET.Element, tag: str, links: Collection[str], where: str) -> str:
    """The link named by the joint's ``<parent>`` or ``<child>`` element."""
    elems = joint.findall(tag)
    if len(elems) != 1:
        raise ModelError(f"{where}: needs exactly one <{tag} link=...>, found {len(elems)}")
    link = (elems[0].get("link") or "").strip()
    if link not in links:
        raise ModelError(
            f"{where}: <{tag} link='{link}'> names no <link> of the file.{_nearest(link, links)}"
        )
    return link


def _reach(start: str, children: dict[str, list[str]]) -> set[str]:
    """Links reached from `start` through the joints (iterative: no recursion limit)."""
    reached, stack = {start}, [start]
    while stack:
        for child in children[stack.pop()]:
            if child not in reached:
                reached.add(child)
                stack.append(child)
    return reached
