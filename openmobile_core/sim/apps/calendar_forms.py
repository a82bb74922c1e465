"""The Calendar's event editor, its date and time pickers, and its choice and delete dialogs.

The editor keeps its non-text values (date, start, duration, repeat, reminder) in its own stack
entry's args; the pickers and choice dialogs stacked above it write into that entry, so nothing is
saved until the user taps Save.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import date
from typing import Any

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps import calendar_data as D
from openmobile_core.sim.apps.calendar_data import CalendarState, Event
from openmobile_core.sim.views import Entry, View

S = CalendarState


def editor_entry(c: Ctx) -> Entry | None:
    """The stack entry under this screen (the editor, for pickers and choice dialogs)."""
    stack = c.phone.s.stacks[c.app.package]
    return stack[-2] if len(stack) >= 2 else None


def edit_args(ev: Event) -> dict[str, Any]:
    return dict(
        id=ev.id,
        date=ev.day.isoformat(),
        start=ev.start,
        duration=ev.duration,
        repeat=ev.repeat,
        reminder=ev.reminder,
    )


def new_args(c: Ctx, day: date) -> dict[str, Any]:
    now = c.now()
    start = min(23 * 60, (now.hour + 1) * 60)
    return dict(
        id=None,
        date=day.isoformat(),
        start=start,
        duration=60,
        repeat="none",
        reminder=c.state.default_reminder,
    )


# editor and its pickers ------------------------------------------------------------------------
def register_editor(app: App) -> None:
    @app.screen(
        "edit",
        title="Event editor",
        kind="form",
        activity=".activities.EventActivity",
        funcs=[
            ("title", "Title", "Type the event's title"),
            ("location", "Location", "Type where the event takes place"),
            ("description", "Description", "Type a description or notes for the event"),
            ("date", "Date", "Pick the event's date"),
            ("time", "Start time", "Pick the event's start time"),
            ("duration", "Duration", "Choose how long the event lasts"),
            ("repeat", "Repeat", "Choose whether and how often the event repeats"),
            ("reminder", "Reminder", "Choose when to be reminded before the event"),
            ("save", "Save", "Save the event with the entered details"),
        ],
    )
    def edit(c: Ctx) -> None:
        s: S = c.state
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

    @app.screen(
        "date_picker",
        title="Select date",
        kind="picker",
        funcs=[
            ("day", "Day", "Pick the day of the month"),
            ("month", "Month", "Pick the month"),
            ("year", "Year", "Pick the year"),
            ("ok", "OK", "Use the picked date for the event"),
            ("cancel", "Cancel", "Keep the event's previous date"),
        ],
    )
    def date_picker(c: Ctx) -> None:
        a = c.entry.args
        today = c.now().date()
        for key, value in (("y", today.year), ("m", today.month), ("d", today.day)):
            a.setdefault(key, value)
        y, m = a["y"], a["m"]
        dim = D.days_in_month(y, m)
        dd = min(a["d"], dim)
        years = list(range(2020, 2036))

        def setter(key: str, base: int) -> Callable[[int], None]:
            def change(i: int) -> None:
                a[key] = base + i
                a["d"] = min(a["d"], D.days_in_month(a["y"], a["m"]))

            return change

        def ok() -> None:
            below = editor_entry(c)
            if below is not None:
                below.args["date"] = date(y, m, dd).isoformat()
            c.pop()

        c.ui.app_bar("Select date", back=c.back())
        c.ui.text(D.fmt_long(date(y, m, dd)), size=T.TITLE, bold=True, h=180, align="center")
        top = c.ui.y
        cols = (("Day", 48, 330), ("Month", 330, 750), ("Year", 750, 1032))
        for label, x1, x2 in cols:
            c.ui.add(
                View(
                    "text",
                    "android.widget.TextView",
                    (x1, top, x2, top + 80),
                    text=label,
                    style={"size": T.SMALL, "color": T.TEXT2, "align": "center"},
                )
            )
        c.ui.spacer(80)
        c.ui.picker(
            "day_picker",
            [str(i) for i in range(1, dim + 1)],
            dd - 1,
            setter("d", 1),
            label="Day",
            x=(48, 330),
            func=c.f("day"),
            advance=False,
        )
        c.ui.picker(
            "month_picker",
            [n[:3] for n in D.MONTHS],
            m - 1,
            setter("m", 1),
            label="Month",
            x=(330, 750),
            func=c.f("month"),
            advance=False,
        )
        c.ui.picker(
            "year_picker",
            [str(v) for v in years],
            years.index(y) if y in years else 0,
            setter("y", years[0]),
            label="Year",
            x=(750, 1032),
            func=c.f("year"),
        )
        c.ui.spacer(40)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Cancel", c.back(), c.f("cancel"))])

    @app.screen(
        "time_picker",
        title="Select time",
        kind="picker",
        funcs=[
            ("hour", "Hour", "Pick the hour of the start time"),
            ("minute", "Minute", "Pick the minutes of the start time"),
            ("ampm", "AM/PM", "Pick AM or PM (12-hour format only)"),
            ("ok", "OK", "Use the picked start time for the event"),
            ("cancel", "Cancel", "Keep the event's previous start time"),
        ],
        state_key=lambda c: "24h" if c.state.use_24h else "12h",
    )
    def time_picker(c: Ctx) -> None:
        s: S = c.state
        a = c.entry.args
        a.setdefault("h", 10)
        a.setdefault("mi", 0)
        h, mi = a["h"], a["mi"]

        def ok() -> None:
            below = editor_entry(c)
            if below is not None:
                below.args["start"] = h * 60 + mi
            c.pop()

        def put(key: str, fn: Callable[[int], int]) -> Callable[[int], None]:
            return lambda i: a.__setitem__(key, fn(i))

        c.ui.app_bar("Select time", back=c.back())
        c.ui.text(D.fmt_time(h * 60 + mi, s.use_24h), size=T.TITLE + 24, bold=True, h=220, align="center")
        minutes = [f"{v:02d}" for v in range(0, 60, 5)]
        if s.use_24h:
            c.ui.picker(
                "hour_picker",
                [f"{v:02d}" for v in range(24)],
                h,
                put("h", lambda i: i),
                label="Hour",
                x=(100, 520),
                func=c.f("hour"),
                advance=False,
            )
            c.ui.picker(
                "minute_picker",
                minutes,
                mi // 5,
                put("mi", lambda i: i * 5),
                label="Minute",
                x=(560, 980),
                func=c.f("minute"),
            )
        else:
            pm = h >= 12
            c.ui.picker(
                "hour_picker",
                [str(v) for v in range(1, 13)],
                (h % 12 or 12) - 1,
                put("h", lambda i: (i + 1) % 12 + (12 if pm else 0)),
                label="Hour",
                x=(48, 370),
                func=c.f("hour"),
                advance=False,
            )
            c.ui.picker(
                "minute_picker",
                minutes,
                mi // 5,
                put("mi", lambda i: i * 5),
                label="Minute",
                x=(380, 700),
                func=c.f("minute"),
                advance=False,
            )
            c.ui.picker(
                "ampm_picker",
                ["AM", "PM"],
                int(pm),
                put("h", lambda i: h % 12 + 12 * i),
                label="AM/PM",
                x=(710, 1032),
                func=c.f("ampm"),
            )
        c.ui.spacer(40)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Cancel", c.back(), c.f("cancel"))])


# dialogs ---------------------------------------------------------------------------------------
def register_dialogs(app: App) -> None:
    def choice(
        screen: str,
        title: str,
        options: list[tuple[str, Any]],
        get: Callable[[Ctx], Any],
        put: Callable[[Ctx, Any], None],
        what: str,
    ) -> None:
        @app.screen(
            screen,
            title=title,
            kind="dialog",
            overlay=True,
            funcs=[("option", title, f"Choose {what}"), ("cancel", "Cancel", "Close without changing")],
        )
        def dialog(c: Ctx) -> None:
            def pick(value: Any) -> Callable[[], None]:
                def handler() -> None:
                    put(c, value)
                    c.pop()

                return handler

            values = [v for _, v in options]
            current = get(c)
            c.ui.dialog(
                title,
                items=[(label, pick(v), c.f("option")) for label, v in options],
                choice=values.index(current) if current in values else -1,
                buttons=[("Cancel", c.back(), c.f("cancel"))],
            )

    def arg_of(key: str) -> Callable[[Ctx], Any]:
        def get(c: Ctx) -> Any:
            below = editor_entry(c)
            return below.args.get(key) if below is not None else None

        return get

    def put_arg(key: str) -> Callable[[Ctx, Any], None]:
        def put(c: Ctx, value: Any) -> None:
            below = editor_entry(c)
            if below is not None:
                below.args[key] = value

        return put

    def reminder_get(c: Ctx) -> Any:
        return c.state.default_reminder if c.arg("target") == "default" else arg_of("reminder")(c)

    def reminder_put(c: Ctx, value: Any) -> None:
        if c.arg("target") == "default":
            c.state.default_reminder = value
        else:
            put_arg("reminder")(c, value)

    choice(
        "repeat",
        "Repeat",
        [(D.REPEAT_LABELS[r], r) for r in D.REPEATS],
        arg_of("repeat"),
        put_arg("repeat"),
        "whether and how often the event repeats",
    )
    choice(
        "reminder",
        "Reminder",
        [(D.REMINDER_LABELS[r], r) for r in D.REMINDERS],
        reminder_get,
        reminder_put,
        "when to be reminded before the event",
    )
    choice(
        "duration",
        "Duration",
        [(D.fmt_duration(v), v) for v in D.DURATIONS],
        arg_of("duration"),
        put_arg("duration"),
        "how long the event lasts",
    )
    choice(
        "week_start",
        "Week starts on",
        [(d, d) for d in D.WEEK_STARTS],
        lambda c: c.state.week_start,
        lambda c, v: setattr(c.state, "week_start", v),
        "the first day of the week",
    )

    @app.screen(
        "delete",
        title="Delete event",
        kind="dialog",
        overlay=True,
        funcs=[
            ("delete", "Delete", "Delete the event for good"),
            ("cancel", "Cancel", "Keep the event"),
        ],
    )
    def delete(c: Ctx) -> None:
        s: S = c.state
        ev = D.find(s, c.arg("id"))

        def confirm() -> None:
            if ev is not None and ev in s.events:
                s.events.remove(ev)
            c.pop()
            c.pop()

        c.ui.dialog(
            "Delete event?",
            message=f'"{ev.title}" will be deleted.' if ev else "This event no longer exists.",
            buttons=[("Cancel", c.back(), c.f("cancel")), ("Delete", confirm, c.f("delete"))],
        )
