"""The simulated phone's records: its whole mutable state and the composed frame (below ``phone.py``, so
the renderer and the XML dump read frames without importing the phone)."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime
from typing import Any

from openmobile_core.sim.app import ScreenDef
from openmobile_core.sim.views import Entry, View

LAUNCHER = "com.google.android.apps.nexuslauncher"
SYSTEM = "android"
START_TIME = datetime(2026, 10, 15, 9, 0, 0)


@dataclass
class PhoneState:
    """Everything a snapshot copies: app data, back stacks, foreground, system dialog, clock."""

    seed: int
    apps: dict[str, Any]
    stacks: dict[str, list[Entry]]
    foreground: str = LAUNCHER
    recents: list[str] = field(default_factory=list)
    system_dialog: Entry | None = None
    system_dialog_app: str = ""
    clock: datetime = START_TIME
    clipboard: str = ""
    inputs: int = 0


@dataclass
class Layer:
    """One window of the composed screen: its views, whether it blocks what lies below, its package."""

    root: View
    package: str
    modal: bool = False
    dismiss: Any = None
    screen: ScreenDef | None = None


@dataclass
class Frame:
    """One composed screen: its windows bottom first, and the ground truth of what it shows."""

    layers: list[Layer]
    keyboard: bool
    package: str
    activity: str
    screen: ScreenDef
    state_id: str
    functionality_ids: tuple[str, ...]
    dark: bool
