"""Clock's secondary screens: the add-city search, world-clock removal, the overflow menu, feedback
and the settings page with its choice dialogs and alarm-volume picker (registered on ``ClockApp``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps import clock_data as D
from openmobile_core.sim.apps.clock_alarms import mark_message
from openmobile_core.sim.apps.clock_data import ClockState

if TYPE_CHECKING:
    from openmobile_core.sim.apps.clock import ClockApp


def register_other(app: ClockApp) -> None:
    @app.screen(
        "city_search",
        title="Add city",
        kind="search",
        funcs=[
            ("query", "Search field", "Type a city or country to filter the list"),
            ("result", "City", "Add this city's world clock", "data"),
            ("clear", "Clear", "Clear the search text"),
        ],
        state_key=lambda c: "query" if c.form("query").strip() else "",
    )
    def city_search(c: Ctx) -> None:
        s: ClockState = c.state
        now = c.now()
        c.ui.app_bar(
            "Add city",
            back=c.back(),
            actions=(("close", "Clear query", lambda: c.set_form("query", ""), c.f("clear")),),
        )
        c.ui.field("query", "Search", hint="Search for a city", func=c.f("query"))
        q = c.form("query").strip().lower()
        hits = [
            city
            for city in D.CITIES
            if city[0] not in s.cities and (not q or q in city[0].lower() or q in city[1].lower())
        ]
        with c.ui.scroll("city_results"):
            if not hits:
                c.ui.empty("No matching cities")
            for name, country, offset in hits:

                def add(name: str = name) -> None:
                    if name not in s.cities:
                        s.cities.append(name)
                    c.pop()

                there = D.city_time(now, s.device_city, name)
                c.ui.row(
                    name,
                    f"{country} · {D.fmt_offset(offset)}",
                    on_click=add,
                    func=c.f("result"),
                    rid="city_result",
                    meta=D.fmt_time(there.hour, there.minute, s.use_24h),
                )

    @app.screen(
        "city_remove",
        title="Remove world clock",
        kind="dialog",
        overlay=True,
        funcs=[
            ("remove", "Remove", "Remove this city's world clock"),
            ("cancel", "Cancel", "Keep the world clock"),
            ("which", "City", "The time difference of the city about to be removed", "data"),
        ],
    )
    def city_remove(c: Ctx) -> None:
        s: ClockState = c.state
        city = c.arg("city", "")

        def remove() -> None:
            if city in s.cities:
                s.cities.remove(city)
            c.pop()

        card = c.ui.dialog(
            f"Remove {city}?",
            message=D.city_summary(c.now(), s.device_city, city),
            buttons=[("Cancel", c.back(), c.f("cancel")), ("Remove", remove, c.f("remove"))],
        )
        mark_message(card, c.f("which"))

    @app.screen(
        "overflow",
        title="More options",
        kind="menu",
        overlay=True,
        funcs=[
            ("settings", "Settings", "Open the clock settings"),
            ("feedback", "Send feedback", "Write and send feedback about the Clock app"),
            ("help", "Help", "Open help for the Clock app (feedback page)"),
        ],
    )
    def overflow(c: Ctx) -> None:
        c.ui.menu(
            [
                ("Settings", lambda: c.replace("settings"), c.f("settings")),
                ("Send feedback", lambda: c.replace("feedback"), c.f("feedback")),
                ("Help", lambda: c.replace("feedback", help=True), c.f("help")),
            ]
        )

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
    def feedback(c: Ctx) -> None:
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
    def settings(c: Ctx) -> None:
        s: ClockState = c.state

        def flip(attr: str) -> Callable[[], None]:
            return lambda: setattr(s, attr, not getattr(s, attr))

        c.ui.app_bar("Settings", back=c.back())
        with c.ui.scroll("settings_list"):
            c.ui.header("Clock")
            c.ui.row("Style", s.style, on_click=c.go("clock_style"), func=c.f("style"))
            c.ui.switch_row(
                "Display time with seconds", s.show_seconds, flip("show_seconds"), func=c.f("seconds")
            )
            c.ui.switch_row(
                "Automatic home clock",
                s.auto_home,
                flip("auto_home"),
                subtitle="While travelling, add a clock for home",
                func=c.f("auto_home"),
            )
            c.ui.row(
                "Home time zone",
                f"({D.fmt_offset(D.offset_of(s.home_city))}) {s.home_city}",
                on_click=c.go("home_tz"),
                func=c.f("home_tz"),
            )
            c.ui.switch_row("Use 24-hour format", s.use_24h, flip("use_24h"), func=c.f("format"))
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
            c.ui.switch_row("Gradually increase volume", s.gradual, flip("gradual"), func=c.f("gradual"))

    def choice_dialog(
        screen: str, title: str, attr: str, options: list[Any], labels: list[str], what: str
    ) -> None:
        @app.screen(
            screen,
            title=title,
            kind="dialog",
            overlay=True,
            funcs=[
                ("option", title, f"Choose the {what}"),
                ("cancel", "Cancel", "Close without changing"),
            ],
        )
        def dialog(c: Ctx) -> None:
            s: ClockState = c.state

            def pick(value: Any) -> Callable[[], None]:
                def handler() -> None:
                    setattr(s, attr, value)
                    c.pop()

                return handler

            current = getattr(s, attr)
            c.ui.dialog(
                title,
                items=[(label, pick(o), c.f("option")) for o, label in zip(options, labels, strict=True)],
                choice=options.index(current) if current in options else -1,
                buttons=[("Cancel", c.back(), c.f("cancel"))],
            )

    choice_dialog("clock_style", "Style", "style", D.STYLES, D.STYLES, "clock face style")
    choice_dialog(
        "home_tz",
        "Home time zone",
        "home_city",
        D.HOME_ZONES,
        [f"({D.fmt_offset(D.offset_of(z))}) {z}" for z in D.HOME_ZONES],
        "home time zone",
    )
    choice_dialog(
        "snooze",
        "Snooze length",
        "snooze",
        D.SNOOZE_MINUTES,
        [f"{m} minute" + ("s" if m != 1 else "") for m in D.SNOOZE_MINUTES],
        "snooze length",
    )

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
    def alarm_volume(c: Ctx) -> None:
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
