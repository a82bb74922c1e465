"""Tasks (``org.tasks``): task list with filters, completion checkboxes, search, lists and settings.

Tasks have a title, description, due date, priority, completed flag and list. ``state`` holds the
records, filters and sorting, ``seed`` the initial tasks, ``widgets`` the task row and the editor's
arguments, ``screens_*`` one function per screen, ``checks`` the checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.tasks import screens_browse, screens_dialogs, screens_editor, screens_lists
from openmobile_core.sim.apps.tasks.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.tasks.seed import seed_state


class TasksApp(App):
    SCREENS = (
        screens_browse.main,
        screens_browse.filters,
        screens_browse.search,
        screens_browse.menu,
        screens_browse.settings,
        screens_lists.lists,
        screens_lists.list_name,
        screens_lists.delete_list,
        screens_editor.edit,
        screens_editor.due_picker,
        screens_dialogs.priority,
        screens_dialogs.list_choice,
        screens_dialogs.sort,
        screens_dialogs.delete,
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
