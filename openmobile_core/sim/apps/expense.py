"""Expense (``com.arduia.expense``): an expense tracker with a dashboard, list, statistics and settings.

Expenses have a name, an amount in cents, a category, a note and a date; the dashboard totals this
week and month, the list filters by category chips, the statistics screen draws per-category bars.
"""

from __future__ import annotations

import calendar
import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.expense_data import (
    CATEGORIES,
    CURRENCIES,
    MONTHS,
    Expense,
    ExpenseState,
    find_expense,
    in_category,
    in_period,
    money,
    newest_first,
    nice_date,
    search_expenses,
    seed_expenses,
    short_date,
    week_start,
)
from openmobile_core.sim.apps.expense_forms import register_forms
from openmobile_core.sim.patterns import menu_screen, opens, search_screen, switch
from openmobile_core.sim.views import View

PERIODS = ["This week", "This month", "All time"]


class ExpenseApp(App):
    package = "com.arduia.expense"
    key = "expense"
    label = "Expense"
    launch_screen = "home"
    main_activity = ".ui.MainActivity"
    icon_color = (46, 125, 50)

    def initial_state(self, rng: random.Random, now: datetime) -> ExpenseState:
        rows = seed_expenses(rng, now)
        expenses = [Expense(i + 1, *row) for i, row in enumerate(rows)]
        return ExpenseState(
            expenses=expenses,
            next_id=len(expenses) + 1,
            currency=rng.choice(["USD", "USD", "USD", "EUR", "CAD"]),
            first_day=rng.choice(["Monday", "Sunday"]),
            reminder=rng.random() < 0.3,
        )

    def register(self) -> None:
        S = ExpenseState

        def expense_row(c: Ctx, e: Expense, func: str) -> None:
            c.ui.row(
                e.name,
                f"{e.category} · {short_date(e.day)}",
                on_click=c.go("detail", expense=e.id),
                func=func,
                icon=e.category,
                rid="expense_row",
                meta=money(e.cents, c.state.currency),
            )

        @self.screen(
            "home",
            title="Expense",
            kind="home",
            funcs=[
                (
                    "totals",
                    "Spending totals",
                    "Totals spent this week and this month; tap for statistics",
                    "data",
                ),
                ("expense", "Recent expense", "One of the latest expenses; tap to see its details", "data"),
                ("all", "See all expenses", "Open the full list of expenses"),
                ("add", "Add expense", "Record a new expense"),
                ("search", "Search", "Search expenses by name"),
                ("more", "More options", "Open the menu with statistics and settings"),
            ],
            state_key=lambda c: "" if c.state.expenses else "empty",
        )
        def home(c: Ctx) -> None:
            s: S = c.state
            today = c.now().date()
            c.ui.app_bar(
                "Expense",
                actions=(
                    ("search", "Search", c.go("search"), c.f("search")),
                    ("more", "More options", c.go("menu"), c.f("more")),
                ),
            )
            c.ui.fab("Add expense", c.go("form"), func=c.f("add"))
            week = sum(e.cents for e in in_period(s, 0, today))
            month = sum(e.cents for e in in_period(s, 1, today))
            with c.ui.scroll("home_list"):
                top = c.ui.y
                c.ui.spacer(300)
                w = (T.WIDTH - 2 * T.MARGIN - 24) // 2
                for i, (label, cents) in enumerate((("This week", week), ("This month", month))):
                    x = T.MARGIN + i * (w + 24)
                    c.ui.add(
                        View(
                            "card",
                            "android.widget.LinearLayout",
                            (x, top + 24, x + w, top + 276),
                            desc=label,
                            rid=c.ui.rid("total_card"),
                            clickable=True,
                            focusable=True,
                            on_click=c.go("stats", tab=i),
                            func=c.f("totals"),
                            children=[
                                _label((x + 40, top + 50, x + w - 24, top + 120), label, T.SMALL, T.TEXT2),
                                _label(
                                    (x + 40, top + 130, x + w - 24, top + 240),
                                    money(cents, s.currency),
                                    T.TITLE,
                                    T.TEXT,
                                    bold=True,
                                    rid=c.ui.rid("total"),
                                ),
                            ],
                        )
                    )
                c.ui.header("Recent expenses")
                recent = newest_first(s.expenses)[:6]
                if not recent:
                    c.ui.empty("No expenses yet. Tap + to add one")
                for e in recent:
                    expense_row(c, e, c.f("expense"))
                c.ui.button("See all expenses", c.go("list"), func=c.f("all"), style="outlined")
                c.ui.spacer(200)

        @self.screen(
            "list",
            title="Expenses",
            kind="list",
            activity=".ui.expense.ExpenseActivity",
            funcs=[
                ("filter", "Category filter", "Show only expenses of one category, or all"),
                (
                    "expense",
                    "Expense",
                    "An expense with its category, date and amount; tap for details",
                    "data",
                ),
                ("month", "Month total", "The total spent in a month of the list", "data"),
                ("add", "Add expense", "Record a new expense"),
                ("search", "Search", "Search expenses by name"),
            ],
            state_key=lambda c: (
                ("filtered" if c.arg("cat") else "") + ("" if in_category(c.state, c.arg("cat")) else "empty")
            ),
        )
        def list_(c: Ctx) -> None:
            s: S = c.state
            cat = c.arg("cat")
            c.ui.app_bar(
                "Expenses", back=c.back(), actions=(("search", "Search", c.go("search"), c.f("search")),)
            )
            labels = ["All", *CATEGORIES]
            _chip_rows(
                c,
                labels,
                labels.index(cat) if cat in labels else 0,
                lambda i: c.set_arg("cat", None if i == 0 else labels[i]),
                c.f("filter"),
            )
            c.ui.fab("Add expense", c.go("form", category=cat), func=c.f("add"))
            items = in_category(s, cat)
            if not items:
                c.ui.empty(f"No {cat} expenses" if cat else "No expenses yet")
                return
            with c.ui.scroll("expense_list"):
                month = None
                for e in items:
                    if (e.day.year, e.day.month) != month:
                        month = (e.day.year, e.day.month)
                        total = sum(x.cents for x in items if (x.day.year, x.day.month) == month)
                        c.ui.text(
                            f"{calendar.month_name[e.day.month]} {e.day.year}  ·  {money(total, s.currency)}",
                            size=T.SMALL,
                            color=T.PRIMARY,
                            bold=True,
                            h=110,
                            rid="month_header",
                            func=c.f("month"),
                        )
                    expense_row(c, e, c.f("expense"))
                c.ui.spacer(200)

        @self.screen(
            "detail",
            title="Expense details",
            kind="detail",
            activity=".ui.expense.ExpenseDetailActivity",
            funcs=[
                ("amount", "Amount", "How much was spent", "data"),
                ("info", "Expense information", "The expense's name, category, date and note", "data"),
                ("edit", "Edit", "Change this expense"),
                ("delete", "Delete", "Delete this expense"),
            ],
        )
        def detail(c: Ctx) -> None:
            s: S = c.state
            e = find_expense(s, c.arg("expense"))
            if e is None:
                c.ui.app_bar("Expense details", back=c.back())
                c.ui.empty("This expense was deleted")
                return
            c.ui.app_bar(
                "Expense details",
                back=c.back(),
                actions=(
                    ("edit", "Edit", c.go("form", expense=e.id), c.f("edit")),
                    ("delete", "Delete", c.go("delete", expense=e.id), c.f("delete")),
                ),
            )
            c.ui.spacer(40)
            c.ui.text(money(e.cents, s.currency), size=T.TITLE + 36, bold=True, h=200, func=c.f("amount"))
            c.ui.text(e.name, size=T.TITLE - 8, h=110, func=c.f("info"))
            c.ui.spacer(40)
            c.ui.row("Category", e.category, func=c.f("info"), icon=e.category)
            c.ui.row("Date", nice_date(e.day), func=c.f("info"), icon="calendar")
            c.ui.row("Note", e.note or "No note", func=c.f("info"), icon="note")

        @self.screen(
            "stats",
            title="Statistics",
            kind="tabs",
            activity=".ui.statistics.StatisticsActivity",
            funcs=[
                ("period", "Period", "Switch between this week, this month and all time"),
                ("total", "Total spent", "The total spent in the selected period", "data"),
                (
                    "category",
                    "Category total",
                    "Spending in one category with a bar; tap to list them",
                    "data",
                ),
            ],
            state_key=lambda c: ["week", "month", "all"][c.arg("tab", 1)],
        )
        def stats(c: Ctx) -> None:
            s: S = c.state
            tab = c.arg("tab", 1)
            today = c.now().date()
            items = in_period(s, tab, today)
            c.ui.app_bar("Statistics", back=c.back())
            c.ui.tabs(PERIODS, tab, lambda i: lambda: c.set_arg("tab", i), func=c.f("period"))
            totals = [(cat, sum(e.cents for e in items if e.category == cat)) for cat in CATEGORIES]
            totals = sorted((t for t in totals if t[1] > 0), key=lambda t: -t[1])
            total = sum(t[1] for t in totals)
            with c.ui.scroll("stats_list"):
                c.ui.spacer(24)
                c.ui.text("Total spent", size=T.SMALL, color=T.TEXT2)
                c.ui.text(money(total, s.currency), size=T.TITLE + 16, bold=True, h=130, func=c.f("total"))
                since = {
                    0: f"Since {short_date(week_start(today, s.first_day))}",
                    1: f"{MONTHS[today.month - 1]} {today.year}",
                }
                c.ui.text(
                    f"{len(items)} expenses  ·  {since.get(tab, 'All records')}", size=T.SMALL, color=T.TEXT2
                )
                c.ui.spacer(24)
                if not totals:
                    c.ui.empty("No expenses in this period")
                top_cents = totals[0][1] if totals else 1
                for cat, cents in totals:
                    _bar(c, cat, cents, top_cents, total, c.f("category"))
                c.ui.spacer(60)

        def found(c: Ctx) -> list[Expense]:
            return search_expenses(c.state, c.form("query"))

        search_screen(
            self,
            "search",
            title="Search expenses",
            funcs=[
                ("query", "Search field", "Type part of an expense's name"),
                ("clear", "Clear search", "Clear the search text"),
                ("result", "Matching expense", "An expense whose name matches; tap for details", "data"),
            ],
            state_key=lambda c: "" if not c.form("query").strip() else ("hits" if found(c) else "none"),
            bar_title="Search expenses",
            label="Search",
            hint="Search by name",
            hits=found,
            row=lambda c, e: expense_row(c, e, c.f("result")),
            no_hits="No matching expenses",
            typed_only=True,
        )

        menu_screen(
            self,
            "menu",
            items=[
                ("list", "All expenses", "Open the full list of expenses", opens("list")),
                ("stats", "Statistics", "Open spending statistics by category", opens("stats")),
                ("settings", "Settings", "Open the app settings", opens("settings")),
            ],
        )

        @self.screen(
            "settings",
            title="Settings",
            kind="settings",
            activity=".ui.settings.SettingsActivity",
            funcs=[
                ("currency", "Currency", "Choose the currency amounts are shown in"),
                ("first_day", "First day of week", "Choose the day a week starts on for weekly totals"),
                ("reminder", "Daily reminder", "Turn the daily reminder to log expenses on or off"),
                ("version", "Version", "The installed app version", "data"),
            ],
        )
        def settings(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Settings", back=c.back())
            c.ui.row(
                "Currency", dict(CURRENCIES)[s.currency], on_click=c.go("currency"), func=c.f("currency")
            )
            c.ui.row("First day of week", s.first_day, on_click=c.go("first_day"), func=c.f("first_day"))
            switch(c, "Daily reminder", "reminder", "reminder", subtitle="Remind me at 20:00 to log expenses")
            c.ui.row("Version", "1.4.2", func=c.f("version"))

        register_forms(self)

    def checkers(self) -> dict[str, Callable[..., bool]]:
        def match(s: ExpenseState, name: str) -> list[Expense]:
            return [e for e in s.expenses if e.name.strip().lower() == name.strip().lower()]

        def exists(
            s: ExpenseState, name: str, amount: float | None = None, category: str | None = None
        ) -> bool:
            return any(
                (amount is None or e.cents == round(amount * 100))
                and (category is None or e.category == category)
                for e in match(s, name)
            )

        return {
            "expense_exists": exists,
            "expense_absent": lambda s, name: not match(s, name),
            "expense_amount_is": lambda s, name, amount: any(
                e.cents == round(amount * 100) for e in match(s, name)
            ),
            "expense_category_is": lambda s, name, cat: any(e.category == cat for e in match(s, name)),
            "expense_note_contains": lambda s, name, text: any(
                text.lower() in e.note.lower() for e in match(s, name)
            ),
            "expense_date_is": lambda s, name, iso: any(e.day.isoformat() == iso for e in match(s, name)),
            "expense_count_is": lambda s, n: len(s.expenses) == n,
            "category_total_is": lambda s, cat, amount: (
                sum(e.cents for e in s.expenses if e.category == cat) == round(amount * 100)
            ),
            "currency_is": lambda s, code: s.currency == code,
            "first_day_is": lambda s, day: s.first_day == day,
            "reminder_is": lambda s, on: s.reminder == on,
        }


# helpers ---------------------------------------------------------------------------------------------
def _label(
    rect, text: str, size: int, color, *, bold: bool = False, rid: str = "", align: str = "left"
) -> View:
    return View(
        "text",
        "android.widget.TextView",
        rect,
        text=text,
        rid=rid,
        style={"size": size, "color": color, "bold": bold, "align": align},
    )


def _chip_rows(c: Ctx, labels: list[str], selected: int, on_select: Callable[[int], None], func: str) -> None:
    """Filter chips wrapped over as many rows as they need (``UI.chips`` lays out one row)."""
    rows: list[list[int]] = [[]]
    x = T.MARGIN
    for i, label in enumerate(labels):
        w = T.text_width(label, T.SMALL) + 72
        if rows[-1] and x + w > T.WIDTH - T.MARGIN:
            rows.append([])
            x = T.MARGIN
        rows[-1].append(i)
        x += w + 20
    for row in rows:
        c.ui.chips(
            [labels[i] for i in row],
            selected - row[0] if selected in row else None,
            lambda j, row=row: lambda: on_select(row[j]),
            func=func,
        )


def _bar(c: Ctx, cat: str, cents: int, top_cents: int, total: int, func: str) -> None:
    """One category's total with a horizontal bar whose width is proportional to its share."""
    top = c.ui.y
    c.ui.spacer(176)
    x1, x2 = T.MARGIN, T.WIDTH - T.MARGIN
    fill = x1 + max(40, (x2 - x1) * cents // max(1, top_cents))
    pct = round(100 * cents / max(1, total))
    c.ui.add(
        View(
            "group",
            "android.widget.LinearLayout",
            (0, top, T.WIDTH, top + 176),
            desc=cat,
            rid=c.ui.rid("category_row"),
            clickable=True,
            focusable=True,
            on_click=c.go("list", cat=cat),
            func=func,
            children=[
                _label((x1, top + 16, 620, top + 96), cat, T.BODY, T.TEXT, rid=c.ui.rid("category")),
                _label(
                    (560, top + 16, x2, top + 96),
                    f"{money(cents, c.state.currency)}  ·  {pct}%",
                    T.SMALL,
                    T.TEXT2,
                    align="right",
                    rid=c.ui.rid("amount"),
                ),
                View("card", "android.view.View", (x1, top + 108, x2, top + 148), rid=c.ui.rid("bar_track")),
                View(
                    "button",  # drawn as a filled pill in the primary colour: the bar itself
                    "android.view.View",
                    (x1, top + 108, fill, top + 148),
                    rid=c.ui.rid("bar"),
                    style={"variant": "filled"},
                ),
            ],
        )
    )
