"""Parse uiautomator2 ``dump_hierarchy()`` XML into ``UIElement`` records, failing with a typed error;
and the checks every device applies to a dump it reads (size bound, text that can be stored).

Text: any Unicode, right-to-left scripts included, is kept as is. A dump read as ``str`` that holds
code points UTF-8 cannot encode (lone UTF-16 surrogates, as a Java string with a broken pair gives) has
each replaced by U+FFFD (``clean_hierarchy``), so the dump can be stored and exported; a dump given as
``bytes`` that is not valid UTF-8 is malformed (``HierarchyParseError``)."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable

from openmobile_core.errors import HierarchyParseError, HierarchyTooLargeError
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


_SURROGATE = re.compile("[\ud800-\udfff]")


def clean_hierarchy(xml: str) -> str:
    """``xml`` with every code point UTF-8 cannot encode (a lone surrogate) replaced by one U+FFFD."""
    try:
        xml.encode("utf-8")
    except UnicodeEncodeError:
        return _SURROGATE.sub("\ufffd", xml)
    return xml


def checked_hierarchy(xml: str, max_bytes: int, where: str = "device") -> str:
    """A dump as a device hands it on: refused unparsed above ``max_bytes`` UTF-8 bytes
    (``HierarchyTooLargeError``, permanent), its unencodable code points replaced (``clean_hierarchy``)."""
    # len() counts code points; UTF-8 needs at most 4 bytes each, so only a long dump is encoded to measure.
    if len(xml) * 4 > max_bytes:
        size = len(xml.encode("utf-8", "surrogatepass"))
        if size > max_bytes:
            raise HierarchyTooLargeError(
                f"{where}: hierarchy dump of {size:,} bytes is larger than devices.max_hierarchy_bytes "
                f"({max_bytes:,}); refused unparsed (raise the limit if the app's screens are really this big)"
            )
    return clean_hierarchy(xml)


def parse_hierarchy(xml: str | bytes, max_bytes: int | None = None) -> list[UIElement]:
    """Every ``<node>`` in document order. Malformed or empty XML raises ``HierarchyParseError``; a dump
    over ``max_bytes`` (when given) ``HierarchyTooLargeError`` before any parsing."""
    if not xml or not xml.strip():
        raise HierarchyParseError("empty hierarchy dump")
    if isinstance(xml, str):
        xml = checked_hierarchy(xml, max_bytes, "parse") if max_bytes is not None else clean_hierarchy(xml)
    elif max_bytes is not None and len(xml) > max_bytes:
        raise HierarchyTooLargeError(f"hierarchy dump of {len(xml):,} bytes is larger than {max_bytes:,}")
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
