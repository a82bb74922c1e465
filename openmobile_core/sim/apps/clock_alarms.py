"""Clock's alarm screens: alarm details with repeat-day chips, the time picker (wheels or typed
input), and the delete, label and sound dialogs (registered on ``ClockApp``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps import clock_data as D
from openmobile_core.sim.apps.clock_data import Alarm, ClockState
from openmobile_core.sim.views import View

if TYPE_CHECKING:
    from openmobile_core.sim.apps.clock import ClockApp


def columns(c: Ctx, labels: list[str], cols: list[tuple[int, int]], h: int = 80) -> None:
    """Small captions side by side (above a row of pickers)."""
    top = c.ui.y
    for label, (x1, x2) in zip(labels, cols, strict=True):
        c.ui.add(
            View(
                "text",
                "android.widget.TextView",
                (x1, top, x2, top + h),
                text=label,
                style={"size": T.SMALL, "color": T.TEXT2, "align": "center"},
            )
        )
    c.ui.y += h


def column_spans(n: int) -> list[tuple[int, int]]:
    gap = 24
    w = (T.WIDTH - 2 * T.MARGIN - (n - 1) * gap) // n
    return [(T.MARGIN + i * (w + gap), T.MARGIN + i * (w + gap) + w) for i in range(n)]


def mark_message(card: View, func: str) -> None:
    """Tag a dialog's message text as data: it names what the dialog acts on."""
    for view in card.children:
        if view.rid == "android:id/message":
            view.func = func


def register_alarms(app: ClockApp) -> None:
    @app.screen(
        "alarm",
        title="Alarm details",
        kind="detail",
        funcs=[
            ("time", "Alarm time", "The alarm's time; tap to change it", "data"),
            ("next", "Next ring", "How long until the alarm rings next", "data"),
            ("enabled", "Alarm on", "Turn the alarm on or off"),
            ("repeat", "Repeat days", "Choose the days of the week the alarm repeats on"),
            ("label", "Label", "Add or change the alarm's label"),
            ("sound", "Alarm sound", "Choose the sound the alarm plays"),
            ("vibrate", "Vibrate", "Turn vibration on or off for this alarm"),
            ("delete", "Delete", "Delete this alarm"),
        ],
    )
    def alarm(c: Ctx) -> None:
        s: ClockState = c.state
        a = D.find_alarm(s, c.arg("aid"))
        if a is None:
            c.ui.app_bar("Alarm", back=c.back())
            c.ui.empty("This alarm was deleted")
            return
        c.ui.app_bar(
            "Alarm",
            back=c.back(),
            actions=(("delete", "Delete alarm", c.go("alarm_delete", aid=a.id), c.f("delete")),),
        )
        with c.ui.scroll("alarm_detail"):
            c.ui.text(
                D.fmt_time(a.hour, a.minute, s.use_24h),
                size=120,
                h=220,
                bold=True,
                rid="alarm_time",
                on_click=c.go("time_picker", aid=a.id),
                func=c.f("time"),
            )
            c.ui.text(D.rings_in(a, c.now()), size=T.SMALL, color=T.TEXT2, rid="next", func=c.f("next"))
            c.ui.switch_row(
                "Alarm on", a.enabled, lambda: setattr(a, "enabled", not a.enabled), func=c.f("enabled")
            )
            c.ui.header("Repeat")
            _day_chips(c, a)
            c.ui.row(
                "Label", a.label or "Add label", on_click=c.go("alarm_label", aid=a.id), func=c.f("label")
            )
            c.ui.row("Alarm sound", a.sound, on_click=c.go("alarm_sound", aid=a.id), func=c.f("sound"))
            c.ui.checkbox_row(
                "Vibrate", a.vibrate, lambda: setattr(a, "vibrate", not a.vibrate), func=c.f("vibrate")
            )
            c.ui.spacer(24)
            c.ui.button(
                "Delete",
                c.go("alarm_delete", aid=a.id),
                func=c.f("delete"),
                style="outlined",
                rid="delete",
            )

    def _day_chips(c: Ctx, a: Alarm) -> None:
        top = c.ui.y
        w, gap = 128, 14
        for d in range(7):

            def flip(d: int = d) -> None:
                a.days = sorted(set(a.days) ^ {d})

            x = T.MARGIN + d * (w + gap)
            c.ui.add(
                View(
                    "chip",
                    "android.widget.CompoundButton",
                    (x, top + 16, x + w, top + 116),
                    text=D.DAYS[d],
                    desc=D.DAY_NAMES[d],
                    rid=c.ui.rid("day_button"),
                    clickable=True,
                    focusable=True,
                    checkable=True,
                    checked=d in a.days,
                    on_click=flip,
                    func=c.f("repeat"),
                )
            )
        c.ui.y += 132

    @app.screen(
        "time_picker",
        title="Set alarm time",
        kind="picker",
        funcs=[
            ("hour", "Hour", "Pick the alarm's hour"),
            ("minute", "Minute", "Pick the alarm's minute"),
            ("ampm", "AM/PM", "Choose AM or PM"),
            ("mode", "Input mode", "Switch between the clock wheels and typing the time"),
            ("ok", "OK", "Save the alarm at the chosen time"),
            ("cancel", "Cancel", "Close without saving the time"),
        ],
        state_key=lambda c: "keyboard" if c.arg("mode") == "keyboard" else "",
    )
    def time_picker(c: Ctx) -> None:
        s: ClockState = c.state
        a = D.find_alarm(s, c.arg("aid"))
        now = c.now()
        h = c.arg("h", a.hour if a else (now.hour + 1) % 24)
        m = c.arg("m", a.minute if a else 0)
        keyboard = c.arg("mode") == "keyboard"

        def typed() -> tuple[int, int] | None:
            hs, ms = c.form("hour").strip(), c.form("minute").strip()
            if not (hs.isdigit() and ms.isdigit()):
                return None
            hh, mm = int(hs), int(ms)
            if s.use_24h:
                return (hh, mm) if hh < 24 and mm < 60 else None
            if not 1 <= hh <= 12 or mm >= 60:
                return None
            return (hh % 12 + (12 if c.arg("h", h) >= 12 else 0), mm)

        def switch_mode() -> None:
            if keyboard:
                got = typed()
                if got is not None:
                    c.set_arg("h", got[0])
                    c.set_arg("m", got[1])
                c.set_arg("mode", "wheel")
                c.entry.focus = None
            else:
                c.set_form("hour", f"{h:02d}" if s.use_24h else str(h % 12 or 12))
                c.set_form("minute", f"{m:02d}")
                c.set_arg("mode", "keyboard")

        def ok() -> None:
            hm = typed() if keyboard else (h, m)
            if hm is None:
                c.set_arg("error", True)
                return
            if a is not None:
                a.hour, a.minute, a.enabled = hm[0], hm[1], True
                c.pop()
                return
            s.alarms.append(Alarm(s.next_id, hm[0], hm[1]))
            s.next_id += 1
            s.tab = "alarm"
            c.replace("alarm", aid=s.next_id - 1)

        c.ui.app_bar(
            "Edit alarm time" if a else "Set alarm time",
            back=c.back(),
            actions=(
                (
                    "clock" if keyboard else "edit",
                    "Switch to clock mode" if keyboard else "Switch to text input mode",
                    switch_mode,
                    c.f("mode"),
                ),
            ),
        )
        if keyboard:
            c.ui.text("Type in time", size=T.SMALL, color=T.TEXT2)
            c.ui.field("hour", "Hour", hint="00" if s.use_24h else "1-12", func=c.f("hour"), rid="input_hour")
            c.ui.field("minute", "Minute", hint="00-59", func=c.f("minute"), on_submit=ok, rid="input_minute")
            if c.arg("error"):
                c.ui.text("Enter a valid time", size=T.SMALL, color=T.DANGER, rid="error")
        else:
            c.ui.text(D.fmt_time(h, m, s.use_24h), size=96, h=200, bold=True, align="center", rid="preview")
        if not s.use_24h:

            def set_pm(i: int) -> Callable[[], None]:
                return lambda: c.set_arg("h", h % 12 + 12 * i)

            if keyboard:
                c.ui.chips(["AM", "PM"], int(h >= 12), set_pm, func=c.f("ampm"))
            else:
                cols = column_spans(3)
                columns(c, ["Hour", "Minute", ""], cols, h=70)
                c.ui.picker(
                    "hour",
                    [str(v) for v in range(1, 13)],
                    (h % 12 or 12) - 1,
                    lambda i: c.set_arg("h", (i + 1) % 12 + (12 if h >= 12 else 0)),
                    label="Hour",
                    x=cols[0],
                    func=c.f("hour"),
                    advance=False,
                )
                c.ui.picker(
                    "minute",
                    [f"{v:02d}" for v in range(60)],
                    m,
                    lambda i: c.set_arg("m", i),
                    label="Minute",
                    x=cols[1],
                    func=c.f("minute"),
                    advance=False,
                )
                c.ui.picker(
                    "ampm",
                    ["AM", "PM"],
                    int(h >= 12),
                    lambda i: set_pm(i)(),
                    label="AM/PM",
                    x=cols[2],
                    func=c.f("ampm"),
                )
        elif not keyboard:
            cols = column_spans(2)
            columns(c, ["Hour", "Minute"], cols, h=70)
            c.ui.picker(
                "hour",
                [f"{v:02d}" for v in range(24)],
                h,
                lambda i: c.set_arg("h", i),
                label="Hour",
                x=cols[0],
                func=c.f("hour"),
                advance=False,
            )
            c.ui.picker(
                "minute",
                [f"{v:02d}" for v in range(60)],
                m,
                lambda i: c.set_arg("m", i),
                label="Minute",
                x=cols[1],
                func=c.f("minute"),
            )
        c.ui.spacer(40)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Cancel", c.back(), c.f("cancel"))])

    @app.screen(
        "alarm_delete",
        title="Delete alarm",
        kind="dialog",
        overlay=True,
        funcs=[
            ("delete", "Delete", "Delete the selected alarm"),
            ("cancel", "Cancel", "Keep the alarm"),
            ("which", "Alarm", "The time and label of the alarm about to be deleted", "data"),
        ],
    )
    def alarm_delete(c: Ctx) -> None:
        s: ClockState = c.state
        a = D.find_alarm(s, c.arg("aid"))

        def delete() -> None:
            if a is not None:
                s.alarms.remove(a)
            c.pop_to("main")

        what = D.fmt_time(a.hour, a.minute, s.use_24h) + (f" · {a.label}" if a.label else "") if a else ""
        card = c.ui.dialog(
            "Delete alarm?",
            message=what,
            buttons=[("Cancel", c.back(), c.f("cancel")), ("Delete", delete, c.f("delete"))],
        )
        mark_message(card, c.f("which"))

    @app.screen(
        "alarm_label",
        title="Alarm label",
        kind="dialog",
        overlay=True,
        funcs=[
            ("field", "Label", "Type a label for the alarm"),
            ("ok", "OK", "Save the alarm's label"),
            ("cancel", "Cancel", "Keep the current label"),
        ],
    )
    def alarm_label(c: Ctx) -> None:
        a = D.find_alarm(c.state, c.arg("aid"))

        def ok() -> None:
            if a is not None:
                a.label = c.form("label").strip()
            c.pop()

        c.ui.dialog(
            "Label",
            fields=[
                dict(
                    key="label",
                    label="Label",
                    value=a.label if a else "",
                    func=c.f("field"),
                    on_submit=ok,
                )
            ],
            buttons=[("Cancel", c.back(), c.f("cancel")), ("OK", ok, c.f("ok"))],
        )

    @app.screen(
        "alarm_sound",
        title="Alarm sound",
        kind="dialog",
        overlay=True,
        funcs=[
            ("option", "Alarm sound", "Choose the sound this alarm plays"),
            ("cancel", "Cancel", "Keep the current sound"),
        ],
    )
    def alarm_sound(c: Ctx) -> None:
        a = D.find_alarm(c.state, c.arg("aid"))

        def pick(sound: str) -> Callable[[], None]:
            def handler() -> None:
                if a is not None:
                    a.sound = sound
                c.pop()

            return handler

        current = a.sound if a else ""
        c.ui.dialog(
            "Alarm sound",
            items=[(o, pick(o), c.f("option")) for o in D.SOUNDS],
            choice=D.SOUNDS.index(current) if current in D.SOUNDS else -1,
            buttons=[("Cancel", c.back(), c.f("cancel"))],
        )
