"""Parse uiautomator2 ``dump_hierarchy()`` XML into ``UIElement`` records, failing with a typed error."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable

from openmobile_core.errors import HierarchyParseError
from openmobile_core.ui.element import Bounds, UIElement

_BOUNDS_RE = re.compile(r"^\[(-?\d+),(-?\d+)\]\[(-?\d+),(-?\d+)\]$")
_BOOL_ATTRS = (
    "checkable",
    "checked",
    "clickable",
    "enabled",
    "focusable",
    "focused",
    "scrollable",
    "long-clickable",
    "password",
    "selected",
)


def parse_bounds(value: str) -> Bounds:
    match = _BOUNDS_RE.match(value.strip())
    if not match:
        raise HierarchyParseError(f"bad bounds {value!r}: expected '[x1,y1][x2,y2]'")
    left, top, right, bottom = (int(g) for g in match.groups())
    return Bounds(left, top, right, bottom)


def _flag(node: ET.Element, name: str) -> bool:
    return node.get(name, "false") == "true"


def parse_hierarchy(xml: str) -> list[UIElement]:
    """Every ``<node>`` in document order. Malformed or empty XML raises ``HierarchyParseError``."""
    if not xml or not xml.strip():
        raise HierarchyParseError("empty hierarchy dump")
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise HierarchyParseError(f"malformed hierarchy XML: {exc}") from None
    if root.tag != "hierarchy":
        raise HierarchyParseError(f"root element is <{root.tag}>, expected <hierarchy>")
    elements: list[UIElement] = []

    def walk(node: ET.Element, depth: int, path: str) -> None:
        for i, child in enumerate(node):
            if child.tag != "node":
                continue
            child_path = f"{path}/{i}" if path else str(i)
            elements.append(_to_element(child, depth, child_path))
            walk(child, depth + 1, child_path)

    walk(root, 0, "")
    return elements


def _to_element(node: ET.Element, depth: int, path: str) -> UIElement:
    try:
        index = int(node.get("index", "0"))
    except ValueError:
        raise HierarchyParseError(f"bad index {node.get('index')!r} at node {path}") from None
    bounds_attr = node.get("bounds")
    if bounds_attr is None:
        raise HierarchyParseError(f"node {path} has no bounds")
    flags = {name.replace("-", "_"): _flag(node, name) for name in _BOOL_ATTRS}
    return UIElement(
        index=index,
        text=node.get("text", ""),
        resource_id=node.get("resource-id", ""),
        class_name=node.get("class", ""),
        package=node.get("package", ""),
        content_desc=node.get("content-desc", ""),
        bounds=parse_bounds(bounds_attr),
        depth=depth,
        path=path,
        hint=node.get("hint", ""),
        **flags,
    )


def topmost_at(elements: Iterable[UIElement], x: int, y: int) -> UIElement | None:
    """The last interactable element in document order whose bounds hold the point (drawn on top)."""
    hit = None
    for element in elements:
        if element.is_interactable and element.bounds.contains(x, y):
            hit = element
    return hit
