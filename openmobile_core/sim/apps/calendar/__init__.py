"""Calendar (``com.simplemobiletools.calendar.pro``): month grid, day view, event details, search.

Events have a title, date, start, duration, description, location, repeat rule and reminder.
``state`` holds the records, recurrence and formatting, ``seed`` the initial events, ``widgets`` the
step header and the editor's arguments, ``screens_*`` one function per screen, ``checks`` the
checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.calendar import screens_browse, screens_dialogs, screens_editor
from openmobile_core.sim.apps.calendar.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.calendar.seed import seed_state


class CalendarApp(App):
    SCREENS = (
        screens_browse.month,
        screens_browse.day,
        screens_browse.event,
        screens_browse.search,
        screens_browse.menu,
        screens_browse.settings,
        screens_editor.edit,
        screens_editor.date_picker,
        screens_editor.time_picker,
        screens_dialogs.repeat,
        screens_dialogs.reminder,
        screens_dialogs.duration,
        screens_dialogs.week_start,
        screens_dialogs.delete,
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
