"""Expense's settings page and its currency and first-day-of-week choices."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.expense.state import CURRENCIES, WEEK_STARTS, ExpenseState
from openmobile_core.sim.patterns import choice_dialog, switch


def settings(app: App) -> None:
    """The settings page: currency, first day of week, daily reminder."""

    @app.screen("settings")
    def build(c: Ctx) -> None:
        s: ExpenseState = c.state
        c.ui.app_bar("Settings", back=c.back())
        c.ui.row("Currency", dict(CURRENCIES)[s.currency], on_click=c.go("currency"), func=c.f("currency"))
        c.ui.row("First day of week", s.first_day, on_click=c.go("first_day"), func=c.f("first_day"))
        switch(c, "Daily reminder", "reminder", "reminder", subtitle="Remind me at 20:00 to log expenses")
        c.ui.row("Version", "1.4.2", func=c.f("version"))


def currency(app: App) -> None:
    """The currency choice."""
    choice_dialog(app, "currency", options=[(label, code) for code, label in CURRENCIES], attr="currency")


def first_day(app: App) -> None:
    """The first-day-of-week choice."""
    choice_dialog(app, "first_day", options=WEEK_STARTS, attr="first_day")
