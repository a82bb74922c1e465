"""One observation of a device: stable hierarchy, screenshot, foreground app and ground truth."""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass

from openmobile_core.device.base import Device
from openmobile_core.errors import HierarchyParseError
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy
from openmobile_core.ui.png import check_png

KEYBOARD_PACKAGES = ("com.google.android.inputmethod.latin",)


def interactable(elements: Iterable[UIElement]) -> list[UIElement]:
    """The elements a walk may act on: interactable ones outside the on-screen keyboard."""
    return [e for e in elements if e.is_interactable and e.package not in KEYBOARD_PACKAGES]


@dataclass(frozen=True, slots=True)
class Observation:
    screenshot: bytes
    hierarchy: str
    elements: tuple[UIElement, ...]
    package: str
    activity: str
    gt_state_id: str | None
    size: tuple[int, int]

    @property
    def interactable(self) -> list[UIElement]:
        return interactable(self.elements)

    def fingerprint(self) -> str:
        """What 'the screen changed' compares: every node's identity, checked/selected/focused state and
        bounds (so toggles and scrolling count as changes)."""
        h = hashlib.sha1()
        for e in self.elements:
            h.update(
                f"{e.class_name}|{e.resource_id}|{e.text}|{e.content_desc}|{e.checked}|{e.selected}|"
                f"{e.focused}|{e.bounds.to_string()}\n".encode()
            )
        h.update(self.package.encode())
        return h.hexdigest()


def observe(device: Device, stable_timeout: float, retries: int = 2) -> Observation:
    """Capture the settled screen. A malformed dump is re-read a few times before it is an error."""
    last: HierarchyParseError | None = None
    for _ in range(retries + 1):
        xml = device.wait_until_stable(timeout=stable_timeout)
        try:
            elements = tuple(parse_hierarchy(xml))
        except HierarchyParseError as exc:
            last = exc
            continue
        shot = device.screenshot()
        check_png(shot, f"{device.serial}: screenshot")  # a cut-off PNG is refused before it is stored
        fg = device.foreground()
        gt = device.ground_truth()
        return Observation(
            shot, xml, elements, fg.package, fg.activity, gt.state_id if gt else None, device.screen_size()
        )
    raise HierarchyParseError(f"hierarchy stayed malformed after {retries + 1} reads: {last}", transient=True)
