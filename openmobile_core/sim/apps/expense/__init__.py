"""Expense (``com.arduia.expense``): an expense tracker with a dashboard, list, statistics and settings.

Expenses have a name, an amount in cents, a category, a note and a date; the dashboard totals this
week and month, the list filters by category chips, the statistics screen draws per-category bars.
``state`` holds the records and helpers, ``seed`` the initial data, ``widgets`` the rows, chips and
bars, ``screens_*`` one function per screen, ``checks`` the checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.expense import screens_browse, screens_edit, screens_settings
from openmobile_core.sim.apps.expense.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.expense.seed import seed_state


class ExpenseApp(App):
    SCREENS = (
        screens_browse.home,
        screens_browse.list_,
        screens_browse.detail,
        screens_browse.stats,
        screens_browse.search,
        screens_browse.menu,
        screens_settings.settings,
        screens_edit.form,
        screens_edit.category,
        screens_edit.date_,
        screens_edit.delete,
        screens_settings.currency,
        screens_settings.first_day,
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
