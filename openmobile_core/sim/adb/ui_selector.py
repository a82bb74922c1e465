"""uiautomator ``UiSelector`` matching over a simulated phone's accessibility dump.

A selector is the dict uiautomator2 sends: the fields set (``text``, ``resourceId``, ``className``,
``descriptionContains``, ``clickable``, …, a ``mask`` of which are set, ``instance``) and optional
``child``/``sibling`` steps. Matching is on the same XML the phone dumps, in document order.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from openmobile_core.errors import HierarchyParseError
from openmobile_core.sim.adb.android import SimAndroid
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy

_STRING_FIELDS: dict[str, tuple[str, str]] = {
    "text": ("text", "eq"),
    "textContains": ("text", "contains"),
    "textMatches": ("text", "matches"),
    "textStartsWith": ("text", "startswith"),
    "className": ("class_name", "eq"),
    "classNameMatches": ("class_name", "matches"),
    "description": ("content_desc", "eq"),
    "descriptionContains": ("content_desc", "contains"),
    "descriptionMatches": ("content_desc", "matches"),
    "descriptionStartsWith": ("content_desc", "startswith"),
    "packageName": ("package", "eq"),
    "packageNameMatches": ("package", "matches"),
    "resourceId": ("resource_id", "eq"),
    "resourceIdMatches": ("resource_id", "matches"),
}
_BOOL_FIELDS = {
    "checkable": "checkable",
    "checked": "checked",
    "clickable": "clickable",
    "longClickable": "long_clickable",
    "scrollable": "scrollable",
    "enabled": "enabled",
    "focusable": "focusable",
    "focused": "focused",
    "selected": "selected",
}
_TESTS: dict[str, Callable[[str, str], bool]] = {
    "eq": lambda value, want: value == want,
    "contains": lambda value, want: want in value,
    "startswith": lambda value, want: value.startswith(want),
    "matches": lambda value, want: re.fullmatch(want, value, re.DOTALL) is not None,
}


def _matches(element: UIElement, selector: dict[str, Any]) -> bool:
    for key, want in selector.items():
        if key in _STRING_FIELDS:
            attr, test = _STRING_FIELDS[key]
            if not _TESTS[test](getattr(element, attr), str(want)):
                return False
        elif key in _BOOL_FIELDS:
            if getattr(element, _BOOL_FIELDS[key]) is not bool(want):
                return False
        elif key == "index" and element.index != int(want):
            return False
    return True


def find_all(dev: SimAndroid, selector: dict[str, Any]) -> list[UIElement]:
    """Every element the selector matches, in document order (``instance`` picks one of them)."""
    with dev.lock:
        xml = dev.phone.hierarchy()
    try:
        elements = parse_hierarchy(xml)
    except HierarchyParseError:
        return []
    found = [e for e in elements if _matches(e, selector)]
    for relation, child in zip(
        selector.get("childOrSibling") or [], selector.get("childOrSiblingSelector") or [], strict=False
    ):
        scope: list[UIElement] = []
        for anchor in found:
            if relation == "child":
                pool = [e for e in elements if e.path.startswith(anchor.path + "/")]
            else:
                parent = anchor.path.rsplit("/", 1)[0] if "/" in anchor.path else ""
                pool = [
                    e
                    for e in elements
                    if e is not anchor and (e.path.rsplit("/", 1)[0] if "/" in e.path else "") == parent
                ]
            scope.extend(e for e in pool if _matches(e, child) and e not in scope)
        found = _instance(scope, child)
    return _instance(found, selector)


def _instance(found: list[UIElement], selector: dict[str, Any]) -> list[UIElement]:
    if "instance" in selector:
        i = int(selector["instance"])
        return found[i : i + 1]
    return found


def find(dev: SimAndroid, selector: dict[str, Any]) -> UIElement | None:
    found = find_all(dev, selector)
    return found[0] if found else None
