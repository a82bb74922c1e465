"""Clock's secondary screens: adding and removing world clocks, the overflow menu, feedback, and the
settings page with its choice dialogs and alarm-volume wheel."""

from __future__ import annotations

import openmobile_core.sim.apps.clock.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.clock.state import ClockState
from openmobile_core.sim.patterns import (
    choice_dialog,
    confirm_dialog,
    menu_screen,
    opens,
    search_screen,
    switch,
)


def city_search(app: App) -> None:
    search_screen(
        app,
        "city_search",
        title="Add city",
        funcs=[
            ("query", "Search field", "Type a city or country to filter the list"),
            ("result", "City", "Add this city's world clock", "data"),
            ("clear", "Clear", "Clear the search text"),
        ],
        state_key=lambda c: "query" if c.form("query").strip() else "",
        bar_title="Add city",
        clear="Clear query",
        label="Search",
        hint="Search for a city",
        hits=_city_hits,
        row=_city_row,
        no_hits="No matching cities",
        list_rid="city_results",
    )


def city_remove(app: App) -> None:
    confirm_dialog(
        app,
        "city_remove",
        title="Remove world clock",
        confirm_id="remove",
        confirm_label="Remove",
        confirm="Remove this city's world clock",
        cancel="Keep the world clock",
        subject=("which", "City", "The time difference of the city about to be removed"),
        heading=lambda c: f"Remove {c.arg('city', '')}?",
        message=lambda c: D.city_summary(c.now(), c.state.device_city, c.arg("city", "")),
        on_confirm=_remove_city,
    )


def _city_hits(c: Ctx) -> list[tuple[str, str, int]]:
    s: ClockState = c.state
    q = c.form("query").strip().lower()
    return [
        city
        for city in D.CITIES
        if city[0] not in s.cities and (not q or q in city[0].lower() or q in city[1].lower())
    ]


def _city_row(c: Ctx, city: tuple[str, str, int]) -> None:
    s: ClockState = c.state
    name, country, offset = city

    def add() -> None:
        if name not in s.cities:
            s.cities.append(name)
        c.pop()

    there = D.city_time(c.now(), s.device_city, name)
    c.ui.row(
        name,
        f"{country} · {D.fmt_offset(offset)}",
        on_click=add,
        func=c.f("result"),
        rid="city_result",
        meta=D.fmt_time(there.hour, there.minute, s.use_24h),
    )


def _remove_city(c: Ctx) -> None:
    city = c.arg("city", "")
    if city in c.state.cities:
        c.state.cities.remove(city)


def overflow(app: App) -> None:
    menu_screen(
        app,
        "overflow",
        items=[
            ("settings", "Settings", "Open the clock settings", opens("settings")),
            ("feedback", "Send feedback", "Write and send feedback about the Clock app", opens("feedback")),
            ("help", "Help", "Open help for the Clock app (feedback page)", opens("feedback", help=True)),
        ],
    )


def feedback(app: App) -> None:
    @app.screen(
        "feedback",
        title="Send feedback",
        kind="form",
        funcs=[
            ("text", "Feedback", "Describe the problem or suggestion"),
            ("logs", "Include logs", "Include system logs with the feedback"),
            ("send", "Send", "Send the feedback"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ClockState = c.state

        def send() -> None:
            text = c.form("feedback").strip()
            if text:
                s.feedback.append(text)
                c.pop()

        c.ui.app_bar("Send feedback", back=c.back(), actions=(("send", "Send", send, c.f("send")),))
        if c.arg("help"):
            c.ui.text("Can't find an answer? Tell us what happened.", size=T.SMALL, color=T.TEXT2)
        c.ui.field(
            "feedback",
            "Describe your issue or suggestion",
            hint="Tell us what went wrong",
            multiline=True,
            lines=4,
            func=c.f("text"),
        )
        logs = bool(c.arg("logs", True))
        c.ui.checkbox_row(
            "Include system logs", logs, lambda: c.set_arg("logs", not logs), func=c.f("logs"), rid="logs"
        )
        c.ui.button("Send", send, func=c.f("send"), rid="send", enabled=bool(c.form("feedback").strip()))


def settings(app: App) -> None:
    @app.screen(
        "settings",
        title="Settings",
        kind="settings",
        activity="com.android.deskclock.settings.SettingsActivity",
        funcs=[
            ("style", "Style", "Choose an analog or digital clock face"),
            ("seconds", "Display time with seconds", "Show or hide seconds on the clock"),
            ("auto_home", "Automatic home clock", "Add a home clock while travelling in another time zone"),
            ("home_tz", "Home time zone", "Choose the home time zone"),
            ("format", "Use 24-hour format", "Show times in 24-hour format instead of AM/PM"),
            ("snooze", "Snooze length", "Choose how long an alarm snoozes"),
            ("volume", "Alarm volume", "Change the alarm volume"),
            ("gradual", "Gradually increase volume", "Make alarms start quietly and get louder"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ClockState = c.state
        c.ui.app_bar("Settings", back=c.back())
        with c.ui.scroll("settings_list"):
            c.ui.header("Clock")
            c.ui.row("Style", s.style, on_click=c.go("clock_style"), func=c.f("style"))
            switch(c, "Display time with seconds", "show_seconds", "seconds")
            switch(
                c,
                "Automatic home clock",
                "auto_home",
                "auto_home",
                subtitle="While travelling, add a clock for home",
            )
            c.ui.row(
                "Home time zone",
                f"({D.fmt_offset(D.offset_of(s.home_city))}) {s.home_city}",
                on_click=c.go("home_tz"),
                func=c.f("home_tz"),
            )
            switch(c, "Use 24-hour format", "use_24h", "format")
            c.ui.header("Alarms")
            c.ui.row(
                "Snooze length",
                f"{s.snooze} minute" + ("s" if s.snooze != 1 else ""),
                on_click=c.go("snooze"),
                func=c.f("snooze"),
            )
            c.ui.row(
                "Alarm volume", f"{s.alarm_volume} of 10", on_click=c.go("alarm_volume"), func=c.f("volume")
            )
            switch(c, "Gradually increase volume", "gradual", "gradual")


def clock_style(app: App) -> None:
    choice_dialog(
        app, "clock_style", title="Style", options=D.STYLES, attr="style", what="the clock face style"
    )


def home_tz(app: App) -> None:
    choice_dialog(
        app,
        "home_tz",
        title="Home time zone",
        options=[(f"({D.fmt_offset(D.offset_of(z))}) {z}", z) for z in D.HOME_ZONES],
        attr="home_city",
        what="the home time zone",
    )


def snooze(app: App) -> None:
    choice_dialog(
        app,
        "snooze",
        title="Snooze length",
        options=[(f"{m} minute" + ("s" if m != 1 else ""), m) for m in D.SNOOZE_MINUTES],
        attr="snooze",
        what="the snooze length",
    )


def alarm_volume(app: App) -> None:
    @app.screen(
        "alarm_volume",
        title="Alarm volume",
        kind="picker",
        funcs=[
            ("picker", "Alarm volume", "Pick the alarm volume from 0 to 10"),
            ("done", "Done", "Apply the alarm volume"),
            ("cancel", "Cancel", "Restore the previous alarm volume and go back"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ClockState = c.state
        if c.arg("orig") is None:
            c.set_arg("orig", s.alarm_volume)

        def cancel() -> None:
            s.alarm_volume = c.arg("orig", s.alarm_volume)
            c.pop()

        c.ui.app_bar("Alarm volume", back=c.back())
        c.ui.text("Swipe to change the alarm volume", size=T.SMALL, color=T.TEXT2)
        c.ui.picker(
            "volume_picker",
            [str(v) for v in range(11)],
            s.alarm_volume,
            lambda i: setattr(s, "alarm_volume", i),
            label="Alarm volume",
            func=c.f("picker"),
        )
        c.ui.buttons([("Done", c.back(), c.f("done")), ("Cancel", cancel, c.f("cancel"))])
