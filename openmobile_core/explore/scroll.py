"""Which scroll moves a screen offers: only where something scrolls, and not towards an end of the
list that the session has seen it reach.

Ours, not the paper's (its walk only clicks and types). Android marks a view ``scrollable`` only
when its content is larger than the view, so a screen without a scrollable node offers no scroll at
all. The dump does not say how far a list is scrolled, so the session tracks it: a screen opens at
the top of its lists (scroll down only); a scroll that moved the list means both ways are open; a
scroll that changed nothing means the list is at that end (the other way only). Any other move that
changes the screen forgets what was known, and the next screen is again assumed at its top.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from openmobile_core.ui.element import UIElement

ScrollKind = Literal["scroll_up", "scroll_down"]
BOTH: tuple[ScrollKind, ...] = ("scroll_up", "scroll_down")


def scroll_target(elements: tuple[UIElement, ...] | list[UIElement]) -> UIElement | None:
    """The element a scroll move swipes on: the largest scrollable one."""
    scrollable = [e for e in elements if e.scrollable and e.bounds.area > 0]
    return max(scrollable, key=lambda e: e.bounds.area) if scrollable else None


def offered_by_hierarchy(elements: tuple[UIElement, ...] | list[UIElement]) -> tuple[ScrollKind, ...]:
    """Both scroll moves where something scrolls, none elsewhere (what a single dump can tell)."""
    return BOTH if scroll_target(elements) is not None else ()


_OPPOSITE: dict[str, ScrollKind] = {"scroll_up": "scroll_down", "scroll_down": "scroll_up"}
_AT_TOP: frozenset[str] = frozenset({"scroll_up"})


@dataclass
class ScrollPositions:
    """Per session: for each list of the current screen (by signature), the directions known closed."""

    closed: dict[str, frozenset[str]] = field(default_factory=dict)

    def offered(self, elements: tuple[UIElement, ...] | list[UIElement]) -> tuple[ScrollKind, ...]:
        target = scroll_target(elements)
        if target is None:
            return ()
        closed = self.closed.get(target.signature(), _AT_TOP)
        return tuple(k for k in BOTH if k not in closed)

    def after(self, kind: str, before: tuple[UIElement, ...] | list[UIElement], changed: bool) -> None:
        """Update with the outcome of a step of ``kind`` taken on the screen ``before``."""
        if kind not in _OPPOSITE:
            if changed:
                self.closed.clear()
            return
        target = scroll_target(before)
        if target is None:
            return
        sig = target.signature()
        closed = self.closed.get(sig, _AT_TOP)
        # A list that moved has left the end it moved away from; one that did not is at this end.
        self.closed[sig] = closed - {_OPPOSITE[kind]} if changed else closed | {kind}
