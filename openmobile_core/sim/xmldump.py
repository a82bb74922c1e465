"""Serialise a composed frame as uiautomator2 ``dump_hierarchy()`` XML (one top-level node per window)."""

from __future__ import annotations

import functools
from xml.sax.saxutils import quoteattr as _quoteattr

from openmobile_core.sim.records import Frame
from openmobile_core.sim.views import View, ViewKind

_HEADER = "<?xml version='1.0' encoding='UTF-8' standalone='yes' ?>\n"


# Attribute values repeat across nodes and dumps (class names, packages, ids, labels): quoting each
# once is a third of a dump's time saved (the offline planner dumps every state it evaluates).
quoteattr = functools.lru_cache(maxsize=1 << 16)(_quoteattr)


def _b(value: bool) -> str:
    return "true" if value else "false"


def _node(view: View, index: int, package: str, depth: int, out: list[str]) -> None:
    x1, y1, x2, y2 = view.rect
    pad = "  " * depth
    attrs = (
        f'index="{index}" text={quoteattr(view.text if not view.password else "•" * len(view.text))} '
        f"resource-id={quoteattr(view.rid)} class={quoteattr(view.cls)} package={quoteattr(package)} "
        f'content-desc={quoteattr(view.desc)} checkable="{_b(view.checkable)}" checked="{_b(view.checked)}" '
        f'clickable="{_b(view.clickable)}" enabled="{_b(view.enabled)}" focusable="{_b(view.focusable)}" '
        f'focused="{_b(view.focused)}" scrollable="{_b(view.scrollable)}" '
        f'long-clickable="{_b(view.long_clickable)}" password="{_b(view.password)}" '
        f'selected="{_b(view.selected)}" visible-to-user="true" bounds="[{x1},{y1}][{x2},{y2}]"'
    )
    if view.cls.endswith("EditText") and view.hint:
        attrs += f" hint={quoteattr(view.hint)}"
    if not view.children:
        out.append(f"{pad}<node {attrs} />")
        return
    out.append(f"{pad}<node {attrs}>")
    for i, child in enumerate(view.children):
        _node(child, i, package, depth + 1, out)
    out.append(f"{pad}</node>")


# A window root of these kinds is drawn but is no accessibility node: the window's nodes are its
# children (a dialog's card, a popup menu). Every other root is the window's one node.
_DRAWN_ONLY: frozenset[ViewKind] = frozenset({"scrim", "popup_layer"})


def dump(frame: Frame) -> str:
    out = [_HEADER + '<hierarchy rotation="0">']
    for i, layer in enumerate(frame.layers):
        root = layer.root
        nodes = root.children if root.kind in _DRAWN_ONLY else [root]
        for node in nodes:
            _node(node, i, layer.package, 1, out)
    out.append("</hierarchy>")
    return "\n".join(out)
