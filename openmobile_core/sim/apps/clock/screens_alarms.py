"""Clock's alarm screens: alarm details with repeat-day chips, the time picker (wheels or typed
input), and the delete, label and sound dialogs."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.clock.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.clock.state import Alarm, ClockState
from openmobile_core.sim.patterns import (
    captions,
    choice_dialog,
    column_spans,
    confirm_dialog,
    flip,
    text_dialog,
    time_wheels,
)
from openmobile_core.sim.views import View


def alarm(app: App) -> None:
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
    def build(c: Ctx) -> None:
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
            c.ui.switch_row("Alarm on", a.enabled, flip(a, "enabled"), func=c.f("enabled"))
            c.ui.header("Repeat")
            day_chips(c, a)
            c.ui.row(
                "Label", a.label or "Add label", on_click=c.go("alarm_label", aid=a.id), func=c.f("label")
            )
            c.ui.row("Alarm sound", a.sound, on_click=c.go("alarm_sound", aid=a.id), func=c.f("sound"))
            c.ui.checkbox_row("Vibrate", a.vibrate, flip(a, "vibrate"), func=c.f("vibrate"))
            c.ui.spacer(24)
            c.ui.button(
                "Delete",
                c.go("alarm_delete", aid=a.id),
                func=c.f("delete"),
                style="outlined",
                rid="delete",
            )


def time_picker(app: App) -> None:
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
    def build(c: Ctx) -> None:
        s: ClockState = c.state
        a = D.find_alarm(s, c.arg("aid"))
        now = c.now()
        h = c.arg("h", a.hour if a else (now.hour + 1) % 24)
        m = c.arg("m", a.minute if a else 0)
        keyboard = c.arg("mode") == "keyboard"
        ok = _save_time(c, a, h, m, keyboard)
        c.ui.app_bar(
            "Edit alarm time" if a else "Set alarm time",
            back=c.back(),
            actions=(
                (
                    "clock" if keyboard else "edit",
                    "Switch to clock mode" if keyboard else "Switch to text input mode",
                    _switch_mode(c, h, m, keyboard),
                    c.f("mode"),
                ),
            ),
        )
        if keyboard:
            _typed_inputs(c, h, ok)
        else:
            _wheel_inputs(c, h, m)
        c.ui.spacer(40)
        c.ui.buttons([("OK", ok, c.f("ok")), ("Cancel", c.back(), c.f("cancel"))])


def _typed_time(c: Ctx, h: int) -> tuple[int, int] | None:
    """The (hour, minute) typed in the time picker's fields, or None when they are not a valid time;
    ``h`` (the hour before typing) gives AM or PM in 12-hour format."""
    s: ClockState = c.state
    hs, ms = c.form("hour").strip(), c.form("minute").strip()
    if not (hs.isdigit() and ms.isdigit()):
        return None
    hh, mm = int(hs), int(ms)
    if s.use_24h:
        return (hh, mm) if hh < 24 and mm < 60 else None
    if not 1 <= hh <= 12 or mm >= 60:
        return None
    return (hh % 12 + (12 if c.arg("h", h) >= 12 else 0), mm)


def _switch_mode(c: Ctx, h: int, m: int, keyboard: bool) -> Callable[[], None]:
    """Between the wheels and the typed fields, carrying the time across."""
    s: ClockState = c.state

    def switch_mode() -> None:
        if keyboard:
            got = _typed_time(c, h)
            if got is not None:
                c.set_arg("h", got[0])
                c.set_arg("m", got[1])
            c.set_arg("mode", "wheel")
            c.focus(None)
        else:
            c.set_form("hour", f"{h:02d}" if s.use_24h else str(h % 12 or 12))
            c.set_form("minute", f"{m:02d}")
            c.set_arg("mode", "keyboard")

    return switch_mode


def _save_time(c: Ctx, a: Alarm | None, h: int, m: int, keyboard: bool) -> Callable[[], None]:
    """OK: set the edited alarm's time (and turn it on), or create a new alarm and open it."""
    s: ClockState = c.state

    def ok() -> None:
        hm = _typed_time(c, h) if keyboard else (h, m)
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

    return ok


def _typed_inputs(c: Ctx, h: int, ok: Callable[[], None]) -> None:
    s: ClockState = c.state
    c.ui.text("Type in time", size=T.SMALL, color=T.TEXT2)
    c.ui.field("hour", "Hour", hint="00" if s.use_24h else "1-12", func=c.f("hour"), rid="input_hour")
    c.ui.field("minute", "Minute", hint="00-59", func=c.f("minute"), on_submit=ok, rid="input_minute")
    if c.arg("error"):
        c.ui.text("Enter a valid time", size=T.SMALL, color=T.DANGER, rid="error")
    if not s.use_24h:
        c.ui.chips(
            ["AM", "PM"],
            int(h >= 12),
            lambda i: lambda: c.set_arg("h", h % 12 + 12 * i),
            func=c.f("ampm"),
        )


def _wheel_inputs(c: Ctx, h: int, m: int) -> None:
    s: ClockState = c.state
    c.ui.text(D.fmt_time(h, m, s.use_24h), size=96, h=200, bold=True, align="center", rid="preview")
    cols = column_spans(2 if s.use_24h else 3)
    captions(c, ["Hour", "Minute", ""][: len(cols)], cols, h=70)
    time_wheels(
        c,
        hour=h,
        minute=m,
        h24=s.use_24h,
        spans=cols,
        set_hour=lambda v: c.set_arg("h", v),
        set_minute=lambda v: c.set_arg("m", v),
    )


def alarm_delete(app: App) -> None:
    confirm_dialog(
        app,
        "alarm_delete",
        title="Delete alarm",
        confirm="Delete the selected alarm",
        cancel="Keep the alarm",
        subject=("which", "Alarm", "The time and label of the alarm about to be deleted"),
        heading="Delete alarm?",
        message=_alarm_summary,
        on_confirm=_delete_alarm,
        pops=0,
    )


def alarm_label(app: App) -> None:
    text_dialog(
        app,
        "alarm_label",
        title="Alarm label",
        heading="Label",
        key="label",
        field=("field", "Label", "Type a label for the alarm"),
        ok="Save the alarm's label",
        cancel="Keep the current label",
        value=lambda c: a.label if (a := _alarm(c)) else "",
        on_ok=_set_label,
    )


def alarm_sound(app: App) -> None:
    choice_dialog(
        app,
        "alarm_sound",
        title="Alarm sound",
        options=D.SOUNDS,
        what="the sound this alarm plays",
        cancel="Keep the current sound",
        current=lambda c: a.sound if (a := _alarm(c)) else "",
        choose=_set_sound,
    )


def day_chips(c: Ctx, a: Alarm) -> None:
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


def _alarm(c: Ctx) -> Alarm | None:
    return D.find_alarm(c.state, c.arg("aid"))


def _alarm_summary(c: Ctx) -> str:
    a = _alarm(c)
    return D.fmt_time(a.hour, a.minute, c.state.use_24h) + (f" · {a.label}" if a.label else "") if a else ""


def _delete_alarm(c: Ctx) -> None:
    a = _alarm(c)
    if a is not None:
        c.state.alarms.remove(a)
    c.pop_to("main")


def _set_label(c: Ctx, text: str) -> bool:
    a = _alarm(c)
    if a is not None:
        a.label = text.strip()
    return True


def _set_sound(c: Ctx, sound: str) -> None:
    a = _alarm(c)
    if a is not None:
        a.sound = sound
