"""The Calendar's event editor and its date and time pickers.

The editor keeps its non-text values (date, start, duration, repeat, reminder) in its own stack
entry's args; the pickers and choice dialogs stacked above it write into that entry, so nothing is
saved until the user taps Save.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import date
from typing import Any

import openmobile_core.sim.apps.calendar.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.calendar.state import CalendarState, Event
from openmobile_core.sim.apps.calendar.widgets import new_args
from openmobile_core.sim.patterns import captions, date_args_from_today, date_wheels, time_wheels


def edit(app: App) -> None:
    """The event editor; nothing is saved until Save."""

    @app.screen("edit")
    def build(c: Ctx) -> None:
        s: CalendarState = c.state
        a = c.entry.args
        for key, value in new_args(c, c.now().date()).items():
            a.setdefault(key, value)
        ev = D.find(s, a.get("id"))

        def save() -> None:
            title = c.form("title").strip()
            if not title:
                return
            target = ev
            if target is None:
                target = Event(s.next_id, title, date.fromisoformat(a["date"]), 0, 60)
                s.next_id += 1
                s.events.append(target)
            target.title = title
            target.day = date.fromisoformat(a["date"])
            target.start, target.duration = a["start"], a["duration"]
            target.repeat, target.reminder = a["repeat"], a["reminder"]
            target.location = c.form("location").strip()
            target.description = c.form("description").strip()
            c.pop()

        new = a.get("id") is None
        c.ui.app_bar(
            "New event" if new else "Edit event",
            back=c.back(),
            actions=(("check", "Save", save, c.f("save")),),
        )
        _fields(c, ev, a, save)


def _fields(c: Ctx, ev: Event | None, a: dict[str, Any], save: Callable[[], None]) -> None:
    """The event editor's fields and its date, time, duration, repeat and reminder rows (from ``a``)."""
    s: CalendarState = c.state
    d = date.fromisoformat(a["date"])
    with c.ui.scroll("editor"):
        c.ui.field("title", "Title", value=ev.title if ev else "", func=c.f("title"), rid="event_title")
        c.ui.field(
            "location",
            "Location",
            value=ev.location if ev else "",
            func=c.f("location"),
            rid="event_location",
        )
        c.ui.field(
            "description",
            "Description",
            value=ev.description if ev else "",
            multiline=True,
            lines=2,
            func=c.f("description"),
            rid="event_description",
        )
        c.ui.spacer(16)
        rows = (
            ("Date", D.fmt_long(d), "date_picker", dict(y=d.year, m=d.month, d=d.day), "date"),
            (
                "Start time",
                D.fmt_time(a["start"], s.use_24h),
                "time_picker",
                dict(h=a["start"] // 60, mi=a["start"] % 60 // 5 * 5),
                "time",
            ),
            ("Duration", D.fmt_duration(a["duration"]), "duration", {}, "duration"),
            ("Repeat", D.REPEAT_LABELS[a["repeat"]], "repeat", {}, "repeat"),
            (
                "Reminder",
                D.REMINDER_LABELS[a["reminder"]],
                "reminder",
                dict(target="event"),
                "reminder",
            ),
        )
        for label, value, screen, args, func in rows:
            c.ui.row(label, value, on_click=c.go(screen, **args), func=c.f(func), rid=f"{func}_row")
        c.ui.button("Save", save, func=c.f("save"))


def date_picker(app: App) -> None:
    """The event date's wheels."""

    @app.screen("date_picker")
    def build(c: Ctx) -> None:
        a = c.entry.args
        date_args_from_today(c)
        y, m = a["y"], a["m"]
        dim = D.days_in_month(y, m)
        dd = min(a["d"], dim)
        years = list(range(2020, 2036))

        def change(key: str, value: int) -> None:
            a[key] = value
            a["d"] = min(a["d"], D.days_in_month(a["y"], a["m"]))

        def ok() -> None:
            c.set_below("date", date(y, m, dd).isoformat())
            c.pop()

        c.ui.app_bar("Select date", back=c.back())
        c.ui.text(D.fmt_long(date(y, m, dd)), size=T.TITLE, bold=True, h=180, align="center")
        captions(c, ["Day", "Month", "Year"], [(48, 330), (330, 750), (750, 1032)])
        date_wheels(
            c, day=dd, month=m, year=y, days=dim, months=[n[:3] for n in D.MONTHS], years=years, change=change
        )
        c.ui.spacer(40)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Cancel", c.back(), c.f("cancel"))])


def time_picker(app: App) -> None:
    """The start time's wheels (with AM/PM in 12-hour format)."""

    @app.screen("time_picker", state_key=lambda c: "24h" if c.state.use_24h else "12h")
    def build(c: Ctx) -> None:
        s: CalendarState = c.state
        a = c.entry.args
        a.setdefault("h", 10)
        a.setdefault("mi", 0)
        h, mi = a["h"], a["mi"]

        def ok() -> None:
            c.set_below("start", h * 60 + mi)
            c.pop()

        c.ui.app_bar("Select time", back=c.back())
        c.ui.text(D.fmt_time(h * 60 + mi, s.use_24h), size=T.TITLE + 24, bold=True, h=220, align="center")
        time_wheels(
            c,
            hour=h,
            minute=mi,
            h24=s.use_24h,
            spans=[(100, 520), (560, 980)] if s.use_24h else [(48, 370), (380, 700), (710, 1032)],
            set_hour=lambda v: a.__setitem__("h", v),
            set_minute=lambda v: a.__setitem__("mi", v),
            step=5,
            suffix="_picker",
        )
        c.ui.spacer(40)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Cancel", c.back(), c.f("cancel"))])
