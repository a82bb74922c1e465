"""Expense's browsing screens: the dashboard, the expense list, an expense's details, the statistics,
search and the overflow menu."""

from __future__ import annotations

import calendar

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.expense.state import (
    CATEGORIES,
    MONTHS,
    PERIODS,
    Expense,
    ExpenseState,
    find_expense,
    in_category,
    in_period,
    money,
    newest_first,
    nice_date,
    search_expenses,
    short_date,
    week_start,
)
from openmobile_core.sim.apps.expense.widgets import bar, chip_rows, expense_row, text_label
from openmobile_core.sim.patterns import gone_page, menu_screen, opens, search_screen
from openmobile_core.sim.views import View


def home(app: App) -> None:
    """The dashboard: this week's and month's totals and the latest expenses."""

    @app.screen("home", state_key=lambda c: "" if c.state.expenses else "empty")
    def build(c: Ctx) -> None:
        s: ExpenseState = c.state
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
                            text_label((x + 40, top + 50, x + w - 24, top + 120), label, T.SMALL, T.TEXT2),
                            text_label(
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


def list_(app: App) -> None:
    """Every expense by month, filtered by the category chips."""

    @app.screen(
        "list",
        state_key=lambda c: (
            ("filtered" if c.arg("cat") else "") + ("" if in_category(c.state, c.arg("cat")) else "empty")
        ),
    )
    def build(c: Ctx) -> None:
        s: ExpenseState = c.state
        cat = c.arg("cat")
        c.ui.app_bar(
            "Expenses", back=c.back(), actions=(("search", "Search", c.go("search"), c.f("search")),)
        )
        labels = ["All", *CATEGORIES]
        chip_rows(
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


def detail(app: App) -> None:
    """One expense's amount, name, category, date and note, with Edit and Delete."""

    @app.screen("detail")
    def build(c: Ctx) -> None:
        s: ExpenseState = c.state
        e = find_expense(s, c.arg("expense"))
        if e is None:
            return gone_page(c, "Expense details", "This expense was deleted")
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


def stats(app: App) -> None:
    """Spending per category as bars, for this week, this month or all time."""

    @app.screen("stats", state_key=lambda c: ["week", "month", "all"][c.arg("tab", 1)])
    def build(c: Ctx) -> None:
        s: ExpenseState = c.state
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
                bar(c, cat, cents, top_cents, total, c.f("category"))
            c.ui.spacer(60)


def _found(c: Ctx) -> list[Expense]:
    return search_expenses(c.state, c.form("query"))


def search(app: App) -> None:
    """Search expenses by name."""
    search_screen(
        app,
        "search",
        bar_title="Search expenses",
        label="Search",
        hint="Search by name",
        hits=_found,
        row=lambda c, e: expense_row(c, e, c.f("result")),
        no_hits="No matching expenses",
        typed_only=True,
    )


def menu(app: App) -> None:
    """The dashboard's overflow menu: all expenses, statistics, settings."""
    menu_screen(
        app,
        "menu",
        items=[("list", opens("list")), ("stats", opens("stats")), ("settings", opens("settings"))],
    )
