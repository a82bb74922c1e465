"""Clock (``com.google.android.deskclock``): alarms, world clocks, timer, stopwatch and settings.

``state`` holds the records, choices and time arithmetic, ``seed`` the initial data, ``screens_*``
one function per screen, ``checks`` the checkers. Every time shown comes from the phone's simulated
clock.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.clock import screens_alarms, screens_secondary, screens_tabs
from openmobile_core.sim.apps.clock.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.clock.seed import seed_state
from openmobile_core.sim.apps.clock.state import ClockState

__all__ = ["ClockApp", "ClockState"]


class ClockApp(App):
    SCREENS = (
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
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
