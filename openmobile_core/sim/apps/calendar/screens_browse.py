"""The Calendar's browsing screens: the month grid, a day's events, an event's details, search, the
overflow menu and settings."""

from __future__ import annotations

from collections.abc import Callable
from datetime import date

import openmobile_core.sim.apps.calendar.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.calendar.state import CalendarState, Event
from openmobile_core.sim.apps.calendar.widgets import edit_args, nav, new_args
from openmobile_core.sim.patterns import does, gone_page, menu_screen, opens, search_screen, switch
from openmobile_core.sim.views import View


def _shown(c: Ctx) -> tuple[int, int]:
    y, m = (c.arg("ym") or D.ym(c.now().year, c.now().month)).split("-")
    return int(y), int(m)


def _day(c: Ctx) -> date:
    return date.fromisoformat(c.arg("date") or c.now().date().isoformat())


def month(app: App) -> None:
    """The month grid; a dot marks days with events."""

    @app.screen("month", state_key=lambda c: D.ym(*_shown(c)))
    def build(c: Ctx) -> None:
        s: CalendarState = c.state
        y, m = _shown(c)
        today = c.now().date()

        def step(delta: int) -> Callable[[], None]:
            return lambda: c.set_arg("ym", D.ym(*D.add_months(y, m, delta)))

        c.ui.app_bar(
            "Calendar",
            actions=(
                ("search", "Search", c.go("search"), c.f("search")),
                ("more", "More options", c.go("menu"), c.f("more")),
            ),
        )
        nav(c, f"{D.MONTHS[m - 1]} {y}", step(-1), step(1), "month")
        top = c.ui.y
        for i, name in enumerate(D.weekday_names(s.week_start)):
            x1, x2 = i * T.WIDTH // 7, (i + 1) * T.WIDTH // 7
            c.ui.add(
                View(
                    "text",
                    "android.widget.TextView",
                    (x1, top, x2, top + 90),
                    text=name,
                    rid=c.ui.rid("weekday"),
                    style={"size": T.SMALL, "color": T.TEXT2, "bold": True, "align": "center"},
                )
            )
        top += 90
        cell_h = 230
        for i, d in enumerate(D.month_cells(y, m, s.week_start)):
            if d is None:
                continue
            x1, x2 = (i % 7) * T.WIDTH // 7, (i % 7 + 1) * T.WIDTH // 7
            y1 = top + (i // 7) * cell_h
            n = len(D.events_on(s, d))
            c.ui.add(
                View(
                    "cell",
                    "android.widget.TextView",
                    (x1, y1, x2, y1 + cell_h),
                    text=str(d.day),
                    desc=f"{D.fmt_long(d)}, {n} event{'s' if n != 1 else ''}",
                    rid=c.ui.rid("day_cell"),
                    clickable=True,
                    focusable=True,
                    selected=d == today,
                    on_click=c.go("day", date=d.isoformat()),
                    func=c.f("day"),
                    style={"dot": n > 0},
                )
            )
        first = today if (today.year, today.month) == (y, m) else date(y, m, 1)
        c.ui.fab("New event", lambda: c.push("edit", **new_args(c, first)), func=c.f("new"))


def day(app: App) -> None:
    """One day's events, with steps to the previous and next day."""

    @app.screen("day", state_key=lambda c: "" if D.events_on(c.state, _day(c)) else "empty")
    def build(c: Ctx) -> None:
        s: CalendarState = c.state
        d = _day(c)

        def step(delta: int) -> Callable[[], None]:
            return lambda: c.set_arg("date", date.fromordinal(d.toordinal() + delta).isoformat())

        c.ui.app_bar(D.fmt_short(d), back=c.back())
        nav(c, D.fmt_long(d), step(-1), step(1), "day")
        events = D.events_on(s, d)
        with c.ui.scroll("day_events"):
            if not events:
                c.ui.empty("No events on this day")
            for ev in events:
                where = f" · {ev.location}" if ev.location else ""
                c.ui.row(
                    ev.title,
                    D.fmt_span(ev, s.use_24h) + where,
                    on_click=c.go("event", id=ev.id),
                    func=c.f("event"),
                    icon="event",
                    rid="event_item",
                    meta=D.REPEAT_LABELS[ev.repeat] if ev.repeat != "none" else "",
                )
        c.ui.fab("New event", lambda: c.push("edit", **new_args(c, d)), func=c.f("new"))


def event(app: App) -> None:
    """One event's date, time, repeat rule, reminder, place and description."""

    @app.screen("event")
    def build(c: Ctx) -> None:
        s: CalendarState = c.state
        ev = D.find(s, c.arg("id"))
        if ev is None:
            return gone_page(c, "Event", "This event no longer exists")
        c.ui.app_bar(
            "Event",
            back=c.back(),
            actions=(
                ("edit", "Edit", c.go("edit", **edit_args(ev)), c.f("edit")),
                ("delete", "Delete", c.go("delete", id=ev.id), c.f("delete")),
            ),
        )
        c.ui.spacer(20)
        c.ui.text(ev.title, size=T.TITLE + 4, bold=True, h=140, rid="detail_title", func=c.f("title"))
        c.ui.spacer(20)
        span = f"{D.fmt_span(ev, s.use_24h)} ({D.fmt_duration(ev.duration)})"
        c.ui.row(D.fmt_long(ev.day), span, func=c.f("when"), rid="detail_time")
        c.ui.row("Repeat", D.REPEAT_LABELS[ev.repeat], func=c.f("info"), rid="detail_repeat")
        c.ui.row("Reminder", D.REMINDER_LABELS[ev.reminder], func=c.f("info"), rid="detail_reminder")
        c.ui.row("Location", ev.location or "No location", func=c.f("info"), rid="detail_location")
        c.ui.header("Description")
        text = D.wrap(ev.description or "No description", T.BODY, T.WIDTH - 2 * T.MARGIN)
        c.ui.text(text, rid="detail_description", h=70 * (text.count("\n") + 1) + 20, func=c.f("info"))


def search(app: App) -> None:
    """Search events by title."""
    search_screen(
        app,
        "search",
        bar_title="Search",
        label="Search events",
        hint="Search events by title",
        field_rid="search_field",
        hits=_search_hits,
        row=_search_row,
        no_hits="No events found",
    )


def menu(app: App) -> None:
    """The month grid's overflow menu: go to today, new event, settings."""
    menu_screen(
        app,
        "menu",
        items=[
            ("today", does(_to_today)),
            ("new", opens("edit", lambda c: new_args(c, c.now().date()))),
            ("settings", opens("settings")),
        ],
    )


def settings(app: App) -> None:
    """The settings page: week start, 24-hour format, default reminder."""

    @app.screen("settings")
    def build(c: Ctx) -> None:
        s: CalendarState = c.state
        c.ui.app_bar("Settings", back=c.back())
        c.ui.header("General")
        c.ui.row("Week starts on", s.week_start, on_click=c.go("week_start"), func=c.f("week_start"))
        switch(c, "Use 24-hour time format", "use_24h", "h24", subtitle="13:00 instead of 1:00 PM")
        c.ui.header("Reminders")
        c.ui.row(
            "Default reminder",
            D.REMINDER_LABELS[s.default_reminder],
            on_click=c.go("reminder", target="default"),
            func=c.f("reminder"),
        )


def _search_hits(c: Ctx) -> list[Event]:
    q = c.form("query").strip().lower()
    hits = [e for e in c.state.events if q in e.title.lower()]
    return sorted(hits, key=lambda e: (e.day, e.start, e.title.lower(), e.id))


def _to_today(c: Ctx) -> None:
    """Close the menu and show the current month in the grid under it."""
    c.pop()
    month = c.top()
    if month is not None:
        month.args["ym"] = D.ym(c.now().year, c.now().month)


def _search_row(c: Ctx, ev: Event) -> None:
    c.ui.row(
        ev.title,
        f"{D.fmt_short(ev.day)}, {ev.day.year} · {D.fmt_time(ev.start, c.state.use_24h)}",
        on_click=c.go("event", id=ev.id),
        func=c.f("result"),
        rid="event_item",
    )
