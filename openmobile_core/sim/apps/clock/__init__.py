"""Clock (``com.google.android.deskclock``): alarms, world clocks, timer, stopwatch and settings.

``state`` holds the records, choices and time arithmetic, ``seed`` the initial data, ``screens_*``
one function per screen, ``checks`` the checkers. Every time shown comes from the phone's simulated
clock.
"""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.clock import screens_alarms, screens_secondary, screens_tabs
from openmobile_core.sim.apps.clock.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.clock.seed import seed_state
from openmobile_core.sim.apps.clock.state import ClockState
from openmobile_core.sim.vocab import CheckerSpec, EntityKind

__all__ = ["ClockApp", "ClockState"]


class ClockApp(App):
    package = "com.google.android.deskclock"
    key = "clock"
    label = "Clock"
    launch_screen = "main"
    main_activity = "com.android.deskclock.DeskClock"
    icon_color = (66, 133, 244)

    def initial_state(self, rng: random.Random, now: datetime) -> ClockState:
        return seed_state(rng, now)

    def register(self) -> None:
        for screen in (
            screens_tabs.main,
            screens_alarms.alarm,
            screens_alarms.time_picker,
            screens_alarms.alarm_delete,
            screens_alarms.alarm_label,
            screens_alarms.alarm_sound,
            screens_secondary.city_search,
            screens_secondary.city_remove,
            screens_secondary.overflow,
            screens_secondary.feedback,
            screens_secondary.settings,
            screens_secondary.clock_style,
            screens_secondary.home_tz,
            screens_secondary.snooze,
            screens_secondary.alarm_volume,
        ):
            screen(self)

    def vocabulary(self) -> tuple[CheckerSpec, ...]:
        return CHECKERS

    def entity_kinds(self) -> tuple[EntityKind, ...]:
        return ENTITIES
