"""Frozen records for one accessibility node and its bounds."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Bounds:
    """Pixel rectangle ``[left, top][right, bottom]`` as uiautomator2 reports it (right/bottom exclusive)."""

    left: int
    top: int
    right: int
    bottom: int

    @property
    def width(self) -> int:
        return self.right - self.left

    @property
    def height(self) -> int:
        return self.bottom - self.top

    @property
    def center(self) -> tuple[int, int]:
        return ((self.left + self.right) // 2, (self.top + self.bottom) // 2)

    @property
    def area(self) -> int:
        return max(0, self.width) * max(0, self.height)

    def contains(self, x: int, y: int) -> bool:
        return self.left <= x < self.right and self.top <= y < self.bottom

    def to_string(self) -> str:
        return f"[{self.left},{self.top}][{self.right},{self.bottom}]"

    def as_tuple(self) -> tuple[int, int, int, int]:
        return (self.left, self.top, self.right, self.bottom)


@dataclass(frozen=True, slots=True)
class UIElement:
    """One node of a uiautomator2 hierarchy dump, with its position in the tree."""

    index: int
    text: str
    resource_id: str
    class_name: str
    package: str
    content_desc: str
    checkable: bool
    checked: bool
    clickable: bool
    enabled: bool
    focusable: bool
    focused: bool
    scrollable: bool
    long_clickable: bool
    password: bool
    selected: bool
    bounds: Bounds
    depth: int = 0
    path: str = ""  # e.g. "0/2/1": child indices from the root, for stable signatures
    hint: str = ""  # an EditText's hint text, when the dump carries one

    @property
    def is_editable(self) -> bool:
        return self.class_name.endswith("EditText")

    @property
    def is_interactable(self) -> bool:
        """Enabled, on screen with positive area, and reacting to at least one kind of input."""
        return (
            self.enabled
            and self.bounds.area > 0
            and (self.clickable or self.long_clickable or self.checkable or self.is_editable)
        )

    @property
    def label(self) -> str:
        """The best human-readable name: text, else content-desc, else the resource-id's name."""
        if self.text:
            return self.text
        if self.content_desc:
            return self.content_desc
        if self.resource_id:
            return self.resource_id.rsplit("/", 1)[-1].replace("_", " ")
        return ""

    def signature(self, *, include_checked: bool = False) -> str:
        """A stable id for 'the same element' across visits: identity fields, not position in a list.

        Bounds are left out so that a scrolled list does not make new elements; the checked state is
        included on request so that toggles count as a change.
        """
        parts = [self.package, self.class_name, self.resource_id, self.content_desc, self.text]
        if include_checked:
            parts.append(str(self.checked))
        return hashlib.sha1("\x1f".join(parts).encode()).hexdigest()[:16]
