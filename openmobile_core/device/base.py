"""The ``Device`` protocol every driver implements, and the records it returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

Key = Literal["back", "home", "enter", "menu"]
KEYS: tuple[str, ...] = ("back", "home", "enter", "menu")


@dataclass(frozen=True, slots=True)
class ForegroundApp:
    package: str
    activity: str


@dataclass(frozen=True, slots=True)
class GroundTruth:
    """What the simulated phone knows about its current screen; never shown in pixels or XML."""

    state_id: str
    template_id: str
    app: str
    functionality_ids: tuple[str, ...]


@runtime_checkable
class Device(Protocol):
    """A phone the factory can observe and act on. Coordinates are integer pixels."""

    serial: str

    def screen_size(self) -> tuple[int, int]: ...

    def screenshot(self) -> bytes:
        """A lossless PNG of the current screen."""
        ...

    def hierarchy(self) -> str:
        """The accessibility tree in uiautomator2 ``dump_hierarchy()`` XML."""
        ...

    def tap(self, x: int, y: int) -> None: ...

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None: ...

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None: ...

    def type_text(self, text: str) -> None:
        """Type into the focused field."""
        ...

    def press_key(self, key: Key) -> None: ...

    def launch_app(self, package: str) -> None: ...

    def stop_app(self, package: str) -> None: ...

    def foreground(self) -> ForegroundApp: ...

    def wait_until_stable(self, timeout: float = 5.0) -> str:
        """Poll the hierarchy until two consecutive dumps are identical; return the stable dump."""
        ...

    def snapshot(self) -> bytes:
        """An opaque token that ``restore`` returns the device to (for episode resets)."""
        ...

    def restore(self, token: bytes) -> None: ...

    def reset_app(self, package: str, seed: int | None = None) -> None:
        """Put ``package`` into a fresh episode state (sim: data from ``seed``; real: configured reset)."""
        ...

    def ground_truth(self) -> GroundTruth | None:
        """Side-channel truth about the current screen; ``None`` on real devices."""
        ...

    def close(self) -> None: ...
