"""Clock's main screen: its four tabs (alarms, world clocks, timer, stopwatch), one function each."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.clock.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.clock.state import Alarm, ClockState
from openmobile_core.sim.patterns import captions, column_spans
from openmobile_core.sim.views import View

TAB_TITLES = {"alarm": "Alarm", "clock": "Clock", "timer": "Timer", "stopwatch": "Stopwatch"}


def main_key(c: Ctx) -> str:
    s: ClockState = c.state
    if s.tab == "alarm":
        return "alarm" if s.alarms else "alarm-empty"
    if s.tab == "clock":
        return "clock-analog" if s.style == "Analog" else "clock"
    if s.tab == "timer":
        return "timer-active" if s.timer_total else "timer"
    return "stopwatch"


def main(app: App) -> None:
    @app.screen(
        "main",
        title="Clock",
        kind="tabs",
        funcs=[
            ("tab", "Tabs", "Switch between the Alarm, Clock, Timer and Stopwatch tabs"),
            ("more", "More options", "Open the menu with Settings and Send feedback"),
            ("alarm", "Alarm", "An alarm with its time and repeat days; open it to edit", "data"),
            ("enable", "Alarm switch", "Turn this alarm on or off"),
            ("add_alarm", "Add alarm", "Create a new alarm by picking its time"),
            ("local_time", "Local time", "The current time and date on the phone", "data"),
            ("home", "Home clock", "The time in the home time zone", "data"),
            ("city", "World clock", "The time in another city; tap to remove it", "data"),
            ("add_city", "Add city", "Search for a city and add its world clock"),
            ("duration", "Timer duration", "Pick the timer's hours, minutes and seconds"),
            ("preset", "Timer preset", "Set the timer to a common duration"),
            ("start_timer", "Start", "Start or resume the timer"),
            ("pause_timer", "Pause", "Pause the running timer"),
            ("reset_timer", "Reset", "Stop and discard the timer"),
            ("add_minute", "+1:00", "Add one minute to the timer"),
            ("remaining", "Time left", "The time left on the timer", "data"),
            ("start_sw", "Start", "Start or resume the stopwatch"),
            ("stop_sw", "Stop", "Stop the stopwatch"),
            ("lap", "Lap", "Record a lap time on the running stopwatch"),
            ("reset_sw", "Reset", "Reset the stopwatch to zero and clear the laps"),
            ("elapsed", "Elapsed time", "The stopwatch's elapsed time", "data"),
            ("lap_row", "Lap", "A recorded lap with its split and total time", "data"),
        ],
        state_key=main_key,
    )
    def build(c: Ctx) -> None:
        s: ClockState = c.state
        c.ui.app_bar(
            TAB_TITLES.get(s.tab, "Clock"),
            actions=(("more", "More options", c.go("overflow"), c.f("more")),),
        )

        def select(i: int) -> Callable[[], None]:
            return lambda: setattr(s, "tab", D.TABS[i])

        tab = s.tab if s.tab in D.TABS else "alarm"
        c.ui.tabs(D.TAB_LABELS, D.TABS.index(tab), select, func=c.f("tab"))
        TAB_BUILDERS[tab](c)


def alarm_tab(c: Ctx) -> None:
    s: ClockState = c.state
    now = c.now()
    if not s.alarms:
        c.ui.empty("No alarms")
    with c.ui.scroll("alarm_list"):
        for a in sorted(s.alarms, key=lambda a: (a.hour, a.minute, a.id)):

            def toggle(a: Alarm = a) -> None:
                a.enabled = not a.enabled

            when = D.schedule(a, now)
            c.ui.row(
                D.fmt_time(a.hour, a.minute, s.use_24h),
                f"{a.label} · {when}" if a.label else when,
                on_click=c.go("alarm", aid=a.id),
                func=c.f("alarm"),
                rid="alarm_row",
                trailing="switch",
                checked=a.enabled,
                on_toggle=toggle,
                trailing_func=c.f("enable"),
            )
        c.ui.spacer(220)
    c.ui.fab("Add alarm", c.go("time_picker"), func=c.f("add_alarm"))


def clock_tab(c: Ctx) -> None:
    s: ClockState = c.state
    now = c.now()
    sec = now.second if s.show_seconds else None
    if s.style == "Analog":
        top = c.ui.y + 20
        c.ui.add(
            View(
                "icon",
                "android.widget.ImageView",
                (290, top, 790, top + 500),
                desc=f"Analog clock, {D.fmt_time(now.hour, now.minute, s.use_24h)}",
                style={"icon": "clock"},
            )
        )
        c.ui.y += 540
        c.ui.text(
            D.fmt_time(now.hour, now.minute, s.use_24h, sec),
            size=T.TITLE,
            align="center",
            rid="digital_clock",
            func=c.f("local_time"),
        )
    else:
        c.ui.text(
            D.fmt_time(now.hour, now.minute, s.use_24h, sec),
            size=150,
            h=280,
            bold=True,
            align="center",
            rid="digital_clock",
            func=c.f("local_time"),
        )
    c.ui.text(
        f"{now:%a}, {now:%b} {now.day}",
        color=T.TEXT2,
        align="center",
        rid="date",
        func=c.f("local_time"),
    )
    with c.ui.scroll("city_list"):
        if s.auto_home and s.home_city != s.device_city:
            there = D.city_time(now, s.device_city, s.home_city)
            c.ui.row(
                f"Home ({s.home_city})",
                D.city_summary(now, s.device_city, s.home_city),
                func=c.f("home"),
                rid="home_clock",
                icon="clock",
                meta=D.fmt_time(there.hour, there.minute, s.use_24h),
            )
        for city in s.cities:
            there = D.city_time(now, s.device_city, city)
            c.ui.row(
                city,
                D.city_summary(now, s.device_city, city),
                on_click=c.go("city_remove", city=city),
                func=c.f("city"),
                rid="city_row",
                meta=D.fmt_time(there.hour, there.minute, s.use_24h),
            )
        if not s.cities:
            c.ui.empty("No world clocks")
        c.ui.spacer(220)
    c.ui.fab("Add city", c.go("city_search"), func=c.f("add_city"))


def timer_tab(c: Ctx) -> None:
    s: ClockState = c.state
    (timer_running if s.timer_total else timer_setup)(c)


def timer_setup(c: Ctx) -> None:
    """The timer tab before a timer is started: duration wheels, presets and Start."""
    s: ClockState = c.state
    cols = column_spans(3)
    c.ui.spacer(40)
    captions(c, ["Hours", "Minutes", "Seconds"], cols)
    for i, (attr, n) in enumerate((("timer_h", 24), ("timer_m", 60), ("timer_s", 60))):
        c.ui.picker(
            f"timer_{attr[-1]}",
            [f"{v:02d}" for v in range(n)],
            getattr(s, attr),
            lambda v, attr=attr: setattr(s, attr, v),
            label=["Hours", "Minutes", "Seconds"][i],
            x=cols[i],
            func=c.f("duration"),
            advance=i == 2,
        )
    presets = [("1 min", 1), ("5 min", 5), ("10 min", 10), ("15 min", 15), ("30 min", 30)]

    def preset(i: int) -> Callable[[], None]:
        def handler() -> None:
            s.timer_h, s.timer_m, s.timer_s = 0, presets[i][1], 0

        return handler

    current = (s.timer_h, s.timer_m, s.timer_s)
    chosen = next((i for i, p in enumerate(presets) if current == (0, p[1], 0)), None)
    c.ui.chips([p[0] for p in presets], chosen, preset, func=c.f("preset"))
    total = s.timer_h * 3600 + s.timer_m * 60 + s.timer_s

    def start() -> None:
        if total:
            s.timer_total = s.timer_remaining = total
            s.timer_since = c.now()

    c.ui.spacer(40)
    c.ui.button("Start", start, func=c.f("start_timer"), rid="start", enabled=total > 0)


def timer_running(c: Ctx) -> None:
    """The timer tab while a timer exists: time left, Pause/Resume, Reset and +1:00."""
    s: ClockState = c.state
    now = c.now()
    left = D.timer_left(s, now)
    running = s.timer_since is not None
    c.ui.spacer(120)
    c.ui.text(
        D.fmt_duration(left) if left or not running else "Time's up",
        size=150,
        h=280,
        bold=True,
        align="center",
        rid="timer_time",
        func=c.f("remaining"),
    )
    status = "Running" if running and left else ("Paused" if not running else "Timer expired")
    c.ui.text(
        f"{status} · {D.fmt_duration(s.timer_total)} timer",
        color=T.TEXT2,
        align="center",
        rid="status",
    )
    c.ui.spacer(80)

    def pause() -> None:
        s.timer_remaining = D.timer_left(s, c.now())
        s.timer_since = None

    def resume() -> None:
        if s.timer_remaining:
            s.timer_since = c.now()

    def reset() -> None:
        s.timer_total = s.timer_remaining = 0
        s.timer_since = None

    def add_minute() -> None:
        s.timer_remaining = D.timer_left(s, c.now()) + 60
        s.timer_total += 60
        if s.timer_since is not None:
            s.timer_since = c.now()

    if not running:
        first = ("Resume", resume, c.f("start_timer"))
    elif left:
        first = ("Pause", pause, c.f("pause_timer"))
    else:
        first = ("Stop", reset, c.f("reset_timer"))
    c.ui.buttons([first, ("Reset", reset, c.f("reset_timer"))])
    c.ui.button("+1:00", add_minute, func=c.f("add_minute"), style="outlined", rid="add_minute")


def stopwatch_tab(c: Ctx) -> None:
    s: ClockState = c.state
    elapsed = D.stopwatch_elapsed(s, c.now())
    running = s.sw_since is not None
    c.ui.spacer(80)
    c.ui.text(
        D.fmt_stopwatch(elapsed),
        size=140,
        h=260,
        bold=True,
        align="center",
        rid="stopwatch_time",
        func=c.f("elapsed"),
    )

    def start() -> None:
        s.sw_since = c.now()

    def stop() -> None:
        s.sw_accum = D.stopwatch_elapsed(s, c.now())
        s.sw_since = None

    def lap() -> None:
        s.laps.append(D.stopwatch_elapsed(s, c.now()))

    def reset() -> None:
        s.sw_accum, s.sw_since, s.laps = 0, None, []

    c.ui.spacer(40)
    if running:
        c.ui.buttons([("Stop", stop, c.f("stop_sw")), ("Lap", lap, c.f("lap"))])
    elif elapsed:
        c.ui.buttons([("Start", start, c.f("start_sw")), ("Reset", reset, c.f("reset_sw"))])
    else:
        c.ui.button("Start", start, func=c.f("start_sw"), rid="start")
    if s.laps:
        c.ui.header(f"Laps ({len(s.laps)})")
    with c.ui.scroll("lap_list"):
        for i in range(len(s.laps) - 1, -1, -1):
            split = s.laps[i] - (s.laps[i - 1] if i else 0)
            c.ui.row(
                f"Lap {i + 1}",
                f"Total {D.fmt_stopwatch(s.laps[i])}",
                func=c.f("lap_row"),
                rid="lap_row",
                meta=D.fmt_stopwatch(split),
            )


TAB_BUILDERS: dict[str, Callable[[Ctx], None]] = {
    "alarm": alarm_tab,
    "clock": clock_tab,
    "timer": timer_tab,
    "stopwatch": stopwatch_tab,
}
