"""Carry out a mobile_use ``Action`` on a ``Device`` (grid → pixels with the one divisor)."""

from __future__ import annotations

from openmobile_core.device.base import Device
from openmobile_core.errors import ActionError
from openmobile_core.ui.actions import Action

_BUTTON_KEYS = {"Back": "back", "Home": "home", "Menu": "menu", "Enter": "enter"}


def perform(device: Device, action: Action) -> None:
    """Execute ``action``; ``answer``, ``wait`` and ``terminate`` do not touch the device."""
    size = device.screen_size()
    if action.type == "click":
        device.tap(*action.pixel(size))
    elif action.type == "long_press":
        device.long_press(*action.pixel(size), seconds=action.time or 1.0)
    elif action.type == "swipe":
        device.swipe(*action.pixel(size), *action.pixel2(size))
    elif action.type == "type":
        device.type_text(action.text or "")
    elif action.type == "system_button":
        device.press_key(_BUTTON_KEYS[action.button or ""])  # type: ignore[arg-type]
    elif action.type in ("answer", "wait", "terminate"):
        return
    else:  # pragma: no cover - Action validates its type
        raise ActionError(f"cannot perform {action.type}")
