"""Hit-testing and clipping of view trees: which view a press lands on, and what of a screen is on it."""

from __future__ import annotations

from openmobile_core.sim.views import View


def inside(rect: tuple[int, int, int, int], x: int, y: int) -> bool:
    return rect[0] <= x < rect[2] and rect[1] <= y < rect[3]


def view_at(root: View, x: int, y: int, *, long: bool) -> View | None:
    """The last view in drawing order under the point that takes this kind of press."""
    hit = None
    for view in root.walk():
        if not view.enabled or not inside(view.rect, x, y):
            continue
        takes = (
            (view.on_long_click is not None or view.long_clickable)
            if long
            else (view.on_click is not None or view.clickable)
        )
        if takes:
            hit = view
    return hit


def clip(root: View, rect: tuple[int, int, int, int]) -> None:
    """Drop views outside ``rect``, clip the rest (children to their parent), keep the drawn rect."""
    kept = []
    for child in root.children:
        clipped = intersect(child.rect, rect)
        if clipped is None:
            continue
        if child.full is None:
            child.full = child.rect
        child.rect = clipped
        clip(child, clipped)
        kept.append(child)
    root.children = kept


def intersect(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> tuple[int, int, int, int] | None:
    x1, y1 = max(a[0], b[0]), max(a[1], b[1])
    x2, y2 = min(a[2], b[2]), min(a[3], b[3])
    if x2 <= x1 or y2 <= y1:
        return None
    return (x1, y1, x2, y2)
