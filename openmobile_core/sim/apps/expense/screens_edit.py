"""Expense's editing screens: the add/edit form with its category dialog and date picker, and the
delete confirmation."""

from __future__ import annotations

import calendar
from datetime import date

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.expense.state import (
    CATEGORIES,
    MONTHS,
    Expense,
    ExpenseState,
    find_expense,
    money,
    nice_date,
    parse_cents,
)
from openmobile_core.sim.patterns import choice_dialog, confirm_dialog, gone_page


def form(app: App) -> None:
    """The add/edit form; the category and date come back from their dialogs."""

    @app.screen("form", state_key=lambda c: "edit" if c.arg("expense") is not None else "")
    def build(c: Ctx) -> None:
        s: ExpenseState = c.state
        e = find_expense(s, c.arg("expense"))
        editing = c.arg("expense") is not None
        title = "Edit expense" if editing else "Add expense"
        if editing and e is None:
            return gone_page(c, title, "This expense was deleted")
        cat = c.arg("category") or (e.category if e else "Food")
        day = date.fromisoformat(c.arg("day")) if c.arg("day") else (e.day if e else c.now().date())

        def save() -> None:
            name = c.form("name").strip()
            cents = parse_cents(c.form("amount"))
            if not name:
                c.set_arg("error", "Enter a name for the expense")
                return
            if cents is None:
                c.set_arg("error", "Enter an amount greater than 0, like 12.50")
                return
            note = c.form("note").strip()
            if e is not None:
                e.name, e.cents, e.category, e.note, e.day = name, cents, cat, note, day
            else:
                s.expenses.append(Expense(s.next_id, name, cents, cat, note, day))
                s.next_id += 1
            c.pop()

        c.ui.app_bar(title, back=c.back(), actions=(("check", "Save", save, c.f("save")),))
        with c.ui.scroll("form_scroll"):
            c.ui.field("name", "Name", value=e.name if e else "", hint="e.g. Lunch", func=c.f("name"))
            c.ui.field(
                "amount",
                "Amount",
                value=f"{e.cents / 100:.2f}" if e else "",
                hint="0.00",
                func=c.f("amount"),
            )
            c.ui.spacer(16)
            c.ui.row("Category", cat, on_click=c.go("category", current=cat), func=c.f("category"), icon=cat)
            c.ui.row(
                "Date",
                nice_date(day),
                on_click=c.go("date", day=day.isoformat()),
                func=c.f("date"),
                icon="calendar",
            )
            c.ui.field("note", "Note", value=e.note if e else "", func=c.f("note"), on_submit=save)
            if c.arg("error"):
                c.ui.text(c.arg("error"), size=T.SMALL, color=T.DANGER, rid="error")
            c.ui.button("Save", save, func=c.f("save"))


def category(app: App) -> None:
    """The form's category choice."""
    choice_dialog(
        app,
        "category",
        options=CATEGORIES,
        current=lambda c: c.arg("current"),
        choose=lambda c, cat: c.set_below("category", cat),
    )


def date_(app: App) -> None:
    """The form's month, day and year wheels."""

    @app.screen("date")
    def build(c: Ctx) -> None:
        base = date.fromisoformat(c.arg("day")) if c.arg("day") else c.now().date()
        y, m = c.arg("y", base.year), c.arg("m", base.month)
        ndays = calendar.monthrange(y, m)[1]
        d = min(c.arg("d", base.day), ndays)
        chosen = date(y, m, d)
        years = list(range(min(2024, y), max(2027, y) + 1))

        def ok() -> None:
            c.set_below("day", chosen.isoformat())
            c.pop()

        def today() -> None:
            now = c.now().date()
            c.set_arg("y", now.year)
            c.set_arg("m", now.month)
            c.set_arg("d", now.day)

        c.ui.app_bar("Select date", back=c.back())
        c.ui.spacer(40)
        c.ui.text(nice_date(chosen), size=T.TITLE, bold=True, h=160, align="center", func=c.f("selected"))
        c.ui.spacer(60)
        w = (T.WIDTH - 2 * T.MARGIN) // 3
        x = T.MARGIN
        c.ui.picker(
            "month_picker",
            MONTHS,
            m - 1,
            lambda i: c.set_arg("m", i + 1),
            label="Month",
            x=(x, x + w),
            func=c.f("month"),
            advance=False,
        )
        c.ui.picker(
            "day_picker",
            [str(i) for i in range(1, ndays + 1)],
            d - 1,
            lambda i: c.set_arg("d", i + 1),
            label="Day",
            x=(x + w, x + 2 * w),
            func=c.f("day"),
            advance=False,
        )
        c.ui.picker(
            "year_picker",
            [str(v) for v in years],
            years.index(y),
            lambda i: c.set_arg("y", years[i]),
            label="Year",
            x=(x + 2 * w, x + 3 * w),
            func=c.f("year"),
        )
        c.ui.spacer(60)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Today", today, c.f("today"))])


def delete(app: App) -> None:
    """The confirmation before deleting an expense."""
    confirm_dialog(
        app, "delete", confirm_id="confirm", heading="Delete expense?", message=_doomed, on_confirm=_delete
    )


def _doomed(c: Ctx) -> str:
    s: ExpenseState = c.state
    e = find_expense(s, c.arg("expense"))
    what = f"{e.name} ({money(e.cents, s.currency)})" if e is not None else "This expense"
    return f"{what} will be removed."


def _delete(c: Ctx) -> None:
    """Remove the expense; the dialog is closed, and so is the expense's details page under it."""
    s: ExpenseState = c.state
    e = find_expense(s, c.arg("expense"))
    if e is not None and e in s.expenses:
        s.expenses.remove(e)
    top = c.top()
    if top is not None and top.screen == "detail" and top.args.get("expense") == c.arg("expense"):
        c.pop()
