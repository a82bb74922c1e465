"""The one way to act: carry out a mobile_use ``Action`` on a phone (grid → pixels with the one divisor).

Typed against ``Actuator``, the few device methods it calls, so that ``ui`` sits below ``device``:
every ``openmobile_core.device`` driver satisfies it structurally.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, Protocol

from openmobile_core.errors import ActionError
from openmobile_core.ui.actions import Action

ButtonKey = Literal["back", "home", "enter", "menu"]
_BUTTON_KEYS: dict[str, ButtonKey] = {"Back": "back", "Home": "home", "Menu": "menu", "Enter": "enter"}


class Actuator(Protocol):
    """What ``perform`` needs of a device: its size in pixels and its input methods."""

    def screen_size(self) -> tuple[int, int]: ...

    def tap(self, x: int, y: int) -> None: ...

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None: ...

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None: ...

    def type_text(self, text: str) -> None: ...

    def press_key(self, key: ButtonKey) -> None: ...


_Size = tuple[int, int]
_HANDLERS: dict[str, Callable[[Actuator, Action, _Size], None]] = {
    "click": lambda d, a, size: d.tap(*a.pixel(size)),
    "long_press": lambda d, a, size: d.long_press(*a.pixel(size), seconds=a.time or 1.0),
    "swipe": lambda d, a, size: d.swipe(*a.pixel(size), *a.pixel2(size)),
    "type": lambda d, a, size: d.type_text(a.text or ""),
    "system_button": lambda d, a, size: d.press_key(_BUTTON_KEYS[a.button or ""]),
    # Replies to the user and the end of an episode: nothing happens on the phone.
    "answer": lambda d, a, size: None,
    "wait": lambda d, a, size: None,
    "terminate": lambda d, a, size: None,
}


def perform(device: Actuator, action: Action) -> None:
    """Execute ``action``; ``answer``, ``wait`` and ``terminate`` do not touch the device."""
    handler = _HANDLERS.get(action.type)
    if handler is None:  # pragma: no cover - Action validates its type
        raise ActionError(f"cannot perform {action.type}")
    handler(device, action, device.screen_size())
