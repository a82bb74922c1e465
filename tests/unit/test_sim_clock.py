"""The simulated Clock app: alarm CRUD through taps and typing, world clocks, timer, stopwatch,
settings, scrolling and checkers."""

from __future__ import annotations

import random

import pytest

from openmobile_core.sim.apps.clock import ClockApp
from openmobile_core.sim.apps.clock.state import DAYS
from openmobile_core.sim.catalog import template_ids
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.sim.walk import random_walk
from tests.sim_driver import SimDriver

PKG = "com.google.android.deskclock"
CHECK = ClockApp().checkers()


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(PKG)
    return p


@pytest.fixture
def d(phone: Phone) -> SimDriver:
    return SimDriver(phone, PKG)


def _new_alarm_typed(d: SimDriver, hour: str, minute: str, pm: bool) -> None:
    d.tap("Add alarm")
    assert d.template() == "clock.time_picker"
    d.tap("Switch to text input mode")
    assert d.state_id() == "clock.time_picker#keyboard"
    d.type_into("input_hour", hour)
    d.type_into("input_minute", minute)
    d.phone.press_key("back")  # hide the keyboard
    if not d.state().use_24h:
        d.tap("PM" if pm else "AM")
    d.tap("OK")


def test_create_label_repeat_and_delete_alarm(phone, d):
    s = d.state()
    s.use_24h = False
    n = len(s.alarms)
    assert not CHECK["alarm_exists"](s, 18, 47)
    _new_alarm_typed(d, "6", "47", pm=True)
    assert d.template() == "clock.alarm"
    assert CHECK["alarm_exists"](s, 18, 47) and CHECK["alarm_enabled"](s, 18, 47)
    assert len(s.alarms) == n + 1
    assert d.get("6:47 PM", rid="alarm_time")

    d.tap("Label", rid="title")
    assert d.template() == "clock.alarm_label"
    d.type_into("label", "Evening run")
    phone.press_key("enter")  # submits the dialog
    assert CHECK["alarm_label_is"](s, 18, 47, "Evening run")
    assert d.template() == "clock.alarm"

    d.tap("Monday")
    d.tap("Wednesday")
    assert CHECK["alarm_repeats_on"](s, 18, 47, ["Mon", "Wed"])
    assert [e.checked for e in d.elements() if e.resource_id.endswith("day_button")] == [
        d in ("Mon", "Wed") for d in DAYS
    ]
    d.tap("Vibrate", rid="checkbox")
    assert CHECK["alarm_vibrate_is"](s, 18, 47, False)
    d.tap("Alarm on", rid="switch")
    assert CHECK["alarm_disabled"](s, 18, 47)

    d.tap("Delete", rid="delete")
    assert d.template() == "clock.alarm_delete"
    d.tap("CANCEL")
    assert CHECK["alarm_exists"](s, 18, 47)
    d.tap("Delete alarm")
    d.tap("DELETE")
    assert CHECK["alarm_absent"](s, 18, 47) and len(s.alarms) == n
    assert d.state_id() == "clock.main#alarm"


def test_wheel_picker_creates_and_edits_alarm_time(phone, d):
    s = d.state()
    s.use_24h = True
    d.tap("Add alarm")
    start = (phone.now().hour + 1) % 24
    hour_next = f"{(start + 1) % 24:02d}"
    d.tap(hour_next)  # the wheel's lower neighbour moves it one step
    minute = next(e for e in d.elements() if e.content_desc == "Minute" and e.scrollable)
    phone.swipe(minute.bounds.center[0], minute.bounds.center[1] + 100, minute.bounds.center[0], 600)
    phone.swipe(minute.bounds.center[0], minute.bounds.center[1] + 100, minute.bounds.center[0], 600)
    assert d.get(f"{hour_next}:02", rid="preview")
    d.tap("OK")
    h = (start + 1) % 24
    assert CHECK["alarm_exists"](s, h, 2)
    aid = s.alarms[-1].id
    # edit: tap the time on the details page, step the minute down once
    d.tap(f"{h:02d}:02", rid="alarm_time")
    assert phone.frame().screen.title == "Set alarm time" and d.get("Edit alarm time")
    d.tap("01")
    d.tap("OK")
    assert CHECK["alarm_exists"](s, h, 1) and CHECK["alarm_absent"](s, h, 2)
    assert s.alarms[-1].id == aid


def test_invalid_typed_time_is_rejected(phone, d):
    s = d.state()
    n = len(s.alarms)
    d.tap("Add alarm")
    d.tap("Switch to text input mode")
    d.type_into("input_hour", "77")
    d.type_into("input_minute", "x")
    phone.press_key("back")
    d.tap("OK")
    assert d.template() == "clock.time_picker" and len(s.alarms) == n
    assert d.get("Enter a valid time")


def test_alarm_switch_in_list_and_scrolling(phone, d):
    s = d.state()
    first = sorted(s.alarms, key=lambda a: (a.hour, a.minute))[0]
    before = first.enabled
    switch = next(e for e in d.elements() if e.class_name == "android.widget.Switch")
    phone.tap(*switch.bounds.center)
    assert first.enabled is not before
    assert CHECK["alarm_enabled"](s, first.hour, first.minute) is (not before)  # seeded times are unique
    assert next(e for e in d.elements() if e.class_name == "android.widget.Switch").checked is (not before)
    assert d.template() == "clock.main"  # the switch did not open the alarm
    rows_before = d.content_texts("title")
    assert len(s.alarms) > 12
    phone.swipe(540, 1900, 540, 500)
    rows_after = d.content_texts("title")
    assert rows_after != rows_before
    assert set(rows_after) - set(rows_before)


def test_world_clock_search_add_and_remove(phone, d):
    s = d.state()
    d.tap("Clock", rid="tab")
    assert d.state_id().startswith("clock.main#clock")
    d.tap("Add city")
    assert d.template() == "clock.city_search"
    all_rows = d.content_texts("title")
    assert len(all_rows) > 8
    d.type_into("query", "united")
    rows = d.content_texts("title")
    assert rows and len(rows) < len(all_rows)
    assert d.state_id() == "clock.city_search#query+kbd"
    phone.clear_text()
    city = next(c for c in ("Tokyo", "Sydney", "Mumbai", "Cairo") if c not in s.cities)
    phone.type_text(city[:4].lower())
    assert city in d.content_texts("title")
    phone.press_key("back")
    d.tap(city)
    assert CHECK["world_clock_exists"](s, city)
    assert d.template() == "clock.main"
    # the row's time is derived from the phone clock and the offsets
    assert city in d.content_texts("title")
    d.tap(city)
    assert d.template() == "clock.city_remove"
    d.tap("REMOVE")
    assert CHECK["world_clock_absent"](s, city)


def test_timer_start_pause_resume_reset(phone, d):
    s = d.state()
    d.tap("Timer", rid="tab")
    assert d.state_id() == "clock.main#timer"
    d.tap("10 min")
    assert (s.timer_h, s.timer_m, s.timer_s) == (0, 10, 0)
    d.tap("Start")
    assert CHECK["timer_running"](s) and CHECK["timer_duration_is"](s, 600)
    assert d.state_id() == "clock.main#timer-active"
    shown = d.content_texts("timer_time")[0]
    for _ in range(3):
        phone.swipe(540, 900, 545, 910)  # inputs advance the simulated clock
    assert d.content_texts("timer_time")[0] < shown
    d.tap("Pause")
    assert not CHECK["timer_running"](s)
    paused = d.content_texts("timer_time")[0]
    phone.swipe(540, 900, 545, 910)
    assert d.content_texts("timer_time")[0] == paused
    d.tap("+1:00")
    assert CHECK["timer_duration_is"](s, 660)
    d.tap("Resume")
    assert CHECK["timer_running"](s)
    d.tap("Reset")
    assert not CHECK["timer_running"](s) and d.state_id() == "clock.main#timer"


def test_stopwatch_laps_and_reset(phone, d):
    s = d.state()
    d.tap("Stopwatch", rid="tab")
    d.tap("Start")
    assert CHECK["stopwatch_running"](s)
    for _ in range(3):
        d.tap("Lap")
    assert CHECK["stopwatch_laps_at_least"](s, 3) and not CHECK["stopwatch_laps_at_least"](s, 4)
    assert d.content_texts("title")[:3] == ["Lap 3", "Lap 2", "Lap 1"]
    d.tap("Stop")
    stopped = d.content_texts("stopwatch_time")[0]
    phone.swipe(540, 900, 545, 910)
    assert d.content_texts("stopwatch_time")[0] == stopped != "00:00.00"
    d.tap("Reset")
    assert s.laps == [] and d.content_texts("stopwatch_time")[0] == "00:00.00"


def test_settings_dialogs_and_24h_format(phone, d):
    s = d.state()
    s.use_24h = False
    d.tap("More options")
    assert d.template() == "clock.overflow"
    d.tap("Settings")
    assert d.template() == "clock.settings"
    d.tap("Style")
    d.tap("Digital" if s.style == "Analog" else "Analog")
    want = s.style
    assert CHECK["clock_style_is"](s, want)
    d.tap("Snooze length")
    d.tap("20 minutes")
    assert CHECK["snooze_length_is"](s, 20)
    d.tap("Home time zone")
    d.tap("(GMT+9) Tokyo")
    assert CHECK["home_time_zone_is"](s, "Tokyo")
    d.tap("Alarm volume")
    level = s.alarm_volume
    d.tap(str(level + 1) if level < 10 else str(level - 1))
    d.tap("Cancel")
    assert CHECK["alarm_volume_is"](s, level)
    d.tap("Alarm volume")
    d.tap(str(level + 1) if level < 10 else str(level - 1))
    d.tap("Done")
    assert not CHECK["alarm_volume_is"](s, level)
    d.tap("Use 24-hour format")
    assert CHECK["use_24h_is"](s, True)
    phone.press_key("back")
    assert all(":" in t and "M" not in t for t in d.content_texts("title"))


def test_feedback_form_sends(phone, d):
    d.tap("More options")
    d.tap("Send feedback")
    assert d.template() == "clock.feedback"
    assert not d.get("Send", rid="send").enabled
    d.type_into("feedback", "Alarm did not ring")
    phone.press_key("back")
    d.tap("Send", rid="send")
    assert d.state().feedback == ["Alarm did not ring"]


def test_checkers_and_checks_round_trip(phone, d):
    assert len(CHECK) >= 6
    s = d.state()
    a = s.alarms[0]
    check = Check.from_dict({"app": PKG, "name": "alarm_exists", "args": [a.hour, a.minute]})
    assert check(phone)
    assert not Check(PKG, "alarm_absent", (a.hour, a.minute))(phone)


def test_catalog_and_determinism():
    app = ClockApp()
    known = template_ids()
    assert all(s.template_id in known for s in app.screens.values())
    assert len({s.kind for s in app.screens.values()}) >= 6
    assert all(len(s.functionalities) >= 2 for s in app.screens.values())

    def run() -> tuple[bytes, str]:
        p = Phone(seed=7)
        random_walk(p, PKG, 120, random.Random("clock"))
        return p.screenshot(), p.hierarchy()

    assert run() == run()
    assert Phone(seed=1).app_state(PKG) != Phone(seed=2).app_state(PKG)
