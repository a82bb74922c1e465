"""The simulated Clock app: alarm CRUD through taps and typing, world clocks, timer, stopwatch,
settings, scrolling and checkers."""

from __future__ import annotations

import random

import pytest

from openmobile_core.sim import theme as T
from openmobile_core.sim.apps.clock import ClockApp
from openmobile_core.sim.apps.clock.state import DAYS
from openmobile_core.sim.catalog import template_ids
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.sim.walk import random_walk
from openmobile_core.ui.hierarchy import parse_hierarchy

PKG = "com.google.android.deskclock"
CHECK = ClockApp().checkers()


def _els(phone: Phone):
    return parse_hierarchy(phone.hierarchy())


def _find(phone: Phone, text: str, *, rid: str | None = None):
    for e in _els(phone):
        if (e.text == text or e.content_desc == text) and (rid is None or e.resource_id.endswith(rid)):
            return e
    raise AssertionError(
        f"no {text!r} on {phone.frame().state_id}: {[e.text for e in _els(phone) if e.text]}"
    )


def _tap(phone: Phone, text: str, *, rid: str | None = None) -> None:
    phone.tap(*_find(phone, text, rid=rid).bounds.center)


def _texts(phone: Phone, rid: str) -> list[str]:
    """Texts of views with this resource id in the content area (below the app bar)."""
    return [
        e.text
        for e in _els(phone)
        if e.resource_id.endswith(f"id/{rid}") and e.text and e.bounds.top >= T.CONTENT_TOP
    ]


def _type_into(phone: Phone, rid: str, text: str) -> None:
    field = next(e for e in _els(phone) if e.is_editable and e.resource_id.endswith(f"id/{rid}"))
    phone.tap(*field.bounds.center)
    phone.clear_text()
    phone.type_text(text)


def _state(phone: Phone):
    return phone.app_state(PKG)


def _template(phone: Phone) -> str:
    return phone.frame().screen.template_id


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(PKG)
    return p


def _new_alarm_typed(phone: Phone, hour: str, minute: str, pm: bool) -> None:
    _tap(phone, "Add alarm")
    assert _template(phone) == "clock.time_picker"
    _tap(phone, "Switch to text input mode")
    assert phone.frame().state_id == "clock.time_picker#keyboard"
    _type_into(phone, "input_hour", hour)
    _type_into(phone, "input_minute", minute)
    phone.press_key("back")  # hide the keyboard
    if not _state(phone).use_24h:
        _tap(phone, "PM" if pm else "AM")
    _tap(phone, "OK")


def test_create_label_repeat_and_delete_alarm(phone):
    s = _state(phone)
    s.use_24h = False
    n = len(s.alarms)
    assert not CHECK["alarm_exists"](s, 18, 47)
    _new_alarm_typed(phone, "6", "47", pm=True)
    assert _template(phone) == "clock.alarm"
    assert CHECK["alarm_exists"](s, 18, 47) and CHECK["alarm_enabled"](s, 18, 47)
    assert len(s.alarms) == n + 1
    assert _find(phone, "6:47 PM", rid="alarm_time")

    _tap(phone, "Label", rid="title")
    assert _template(phone) == "clock.alarm_label"
    _type_into(phone, "label", "Evening run")
    phone.press_key("enter")  # submits the dialog
    assert CHECK["alarm_label_is"](s, 18, 47, "Evening run")
    assert _template(phone) == "clock.alarm"

    _tap(phone, "Monday")
    _tap(phone, "Wednesday")
    assert CHECK["alarm_repeats_on"](s, 18, 47, ["Mon", "Wed"])
    assert [e.checked for e in _els(phone) if e.resource_id.endswith("day_button")] == [
        d in ("Mon", "Wed") for d in DAYS
    ]
    _tap(phone, "Vibrate", rid="checkbox")
    assert CHECK["alarm_vibrate_is"](s, 18, 47, False)
    _tap(phone, "Alarm on", rid="switch")
    assert CHECK["alarm_disabled"](s, 18, 47)

    _tap(phone, "Delete", rid="delete")
    assert _template(phone) == "clock.alarm_delete"
    _tap(phone, "CANCEL")
    assert CHECK["alarm_exists"](s, 18, 47)
    _tap(phone, "Delete alarm")
    _tap(phone, "DELETE")
    assert CHECK["alarm_absent"](s, 18, 47) and len(s.alarms) == n
    assert phone.frame().state_id == "clock.main#alarm"


def test_wheel_picker_creates_and_edits_alarm_time(phone):
    s = _state(phone)
    s.use_24h = True
    _tap(phone, "Add alarm")
    start = (phone.now().hour + 1) % 24
    hour_next = f"{(start + 1) % 24:02d}"
    _tap(phone, hour_next)  # the wheel's lower neighbour moves it one step
    minute = next(e for e in _els(phone) if e.content_desc == "Minute" and e.scrollable)
    phone.swipe(minute.bounds.center[0], minute.bounds.center[1] + 100, minute.bounds.center[0], 600)
    phone.swipe(minute.bounds.center[0], minute.bounds.center[1] + 100, minute.bounds.center[0], 600)
    assert _find(phone, f"{hour_next}:02", rid="preview")
    _tap(phone, "OK")
    h = (start + 1) % 24
    assert CHECK["alarm_exists"](s, h, 2)
    aid = s.alarms[-1].id
    # edit: tap the time on the details page, step the minute down once
    _tap(phone, f"{h:02d}:02", rid="alarm_time")
    assert phone.frame().screen.title == "Set alarm time" and _find(phone, "Edit alarm time")
    _tap(phone, "01")
    _tap(phone, "OK")
    assert CHECK["alarm_exists"](s, h, 1) and CHECK["alarm_absent"](s, h, 2)
    assert s.alarms[-1].id == aid


def test_invalid_typed_time_is_rejected(phone):
    s = _state(phone)
    n = len(s.alarms)
    _tap(phone, "Add alarm")
    _tap(phone, "Switch to text input mode")
    _type_into(phone, "input_hour", "77")
    _type_into(phone, "input_minute", "x")
    phone.press_key("back")
    _tap(phone, "OK")
    assert _template(phone) == "clock.time_picker" and len(s.alarms) == n
    assert _find(phone, "Enter a valid time")


def test_alarm_switch_in_list_and_scrolling(phone):
    s = _state(phone)
    first = sorted(s.alarms, key=lambda a: (a.hour, a.minute))[0]
    before = first.enabled
    switch = next(e for e in _els(phone) if e.class_name == "android.widget.Switch")
    phone.tap(*switch.bounds.center)
    assert first.enabled is not before
    assert CHECK["alarm_enabled"](s, first.hour, first.minute) is (not before)  # seeded times are unique
    assert next(e for e in _els(phone) if e.class_name == "android.widget.Switch").checked is (not before)
    assert phone.frame().screen.template_id == "clock.main"  # the switch did not open the alarm
    rows_before = _texts(phone, "title")
    assert len(s.alarms) > 12
    phone.swipe(540, 1900, 540, 500)
    rows_after = _texts(phone, "title")
    assert rows_after != rows_before
    assert set(rows_after) - set(rows_before)


def test_world_clock_search_add_and_remove(phone):
    s = _state(phone)
    _tap(phone, "Clock", rid="tab")
    assert phone.frame().state_id.startswith("clock.main#clock")
    _tap(phone, "Add city")
    assert _template(phone) == "clock.city_search"
    all_rows = _texts(phone, "title")
    assert len(all_rows) > 8
    _type_into(phone, "query", "united")
    rows = _texts(phone, "title")
    assert rows and len(rows) < len(all_rows)
    assert phone.frame().state_id == "clock.city_search#query+kbd"
    phone.clear_text()
    city = next(c for c in ("Tokyo", "Sydney", "Mumbai", "Cairo") if c not in s.cities)
    phone.type_text(city[:4].lower())
    assert city in _texts(phone, "title")
    phone.press_key("back")
    _tap(phone, city)
    assert CHECK["world_clock_exists"](s, city)
    assert _template(phone) == "clock.main"
    # the row's time is derived from the phone clock and the offsets
    assert city in _texts(phone, "title")
    _tap(phone, city)
    assert _template(phone) == "clock.city_remove"
    _tap(phone, "REMOVE")
    assert CHECK["world_clock_absent"](s, city)


def test_timer_start_pause_resume_reset(phone):
    s = _state(phone)
    _tap(phone, "Timer", rid="tab")
    assert phone.frame().state_id == "clock.main#timer"
    _tap(phone, "10 min")
    assert (s.timer_h, s.timer_m, s.timer_s) == (0, 10, 0)
    _tap(phone, "Start")
    assert CHECK["timer_running"](s) and CHECK["timer_duration_is"](s, 600)
    assert phone.frame().state_id == "clock.main#timer-active"
    shown = _texts(phone, "timer_time")[0]
    for _ in range(3):
        phone.swipe(540, 900, 545, 910)  # inputs advance the simulated clock
    assert _texts(phone, "timer_time")[0] < shown
    _tap(phone, "Pause")
    assert not CHECK["timer_running"](s)
    paused = _texts(phone, "timer_time")[0]
    phone.swipe(540, 900, 545, 910)
    assert _texts(phone, "timer_time")[0] == paused
    _tap(phone, "+1:00")
    assert CHECK["timer_duration_is"](s, 660)
    _tap(phone, "Resume")
    assert CHECK["timer_running"](s)
    _tap(phone, "Reset")
    assert not CHECK["timer_running"](s) and phone.frame().state_id == "clock.main#timer"


def test_stopwatch_laps_and_reset(phone):
    s = _state(phone)
    _tap(phone, "Stopwatch", rid="tab")
    _tap(phone, "Start")
    assert CHECK["stopwatch_running"](s)
    for _ in range(3):
        _tap(phone, "Lap")
    assert CHECK["stopwatch_laps_at_least"](s, 3) and not CHECK["stopwatch_laps_at_least"](s, 4)
    assert _texts(phone, "title")[:3] == ["Lap 3", "Lap 2", "Lap 1"]
    _tap(phone, "Stop")
    stopped = _texts(phone, "stopwatch_time")[0]
    phone.swipe(540, 900, 545, 910)
    assert _texts(phone, "stopwatch_time")[0] == stopped != "00:00.00"
    _tap(phone, "Reset")
    assert s.laps == [] and _texts(phone, "stopwatch_time")[0] == "00:00.00"


def test_settings_dialogs_and_24h_format(phone):
    s = _state(phone)
    s.use_24h = False
    _tap(phone, "More options")
    assert _template(phone) == "clock.overflow"
    _tap(phone, "Settings")
    assert _template(phone) == "clock.settings"
    _tap(phone, "Style")
    _tap(phone, "Digital" if s.style == "Analog" else "Analog")
    want = s.style
    assert CHECK["clock_style_is"](s, want)
    _tap(phone, "Snooze length")
    _tap(phone, "20 minutes")
    assert CHECK["snooze_length_is"](s, 20)
    _tap(phone, "Home time zone")
    _tap(phone, "(GMT+9) Tokyo")
    assert CHECK["home_time_zone_is"](s, "Tokyo")
    _tap(phone, "Alarm volume")
    level = s.alarm_volume
    _tap(phone, str(level + 1) if level < 10 else str(level - 1))
    _tap(phone, "Cancel")
    assert CHECK["alarm_volume_is"](s, level)
    _tap(phone, "Alarm volume")
    _tap(phone, str(level + 1) if level < 10 else str(level - 1))
    _tap(phone, "Done")
    assert not CHECK["alarm_volume_is"](s, level)
    _tap(phone, "Use 24-hour format")
    assert CHECK["use_24h_is"](s, True)
    phone.press_key("back")
    assert all(":" in t and "M" not in t for t in _texts(phone, "title"))


def test_feedback_form_sends(phone):
    _tap(phone, "More options")
    _tap(phone, "Send feedback")
    assert _template(phone) == "clock.feedback"
    assert not _find(phone, "Send", rid="send").enabled
    _type_into(phone, "feedback", "Alarm did not ring")
    phone.press_key("back")
    _tap(phone, "Send", rid="send")
    assert _state(phone).feedback == ["Alarm did not ring"]


def test_checkers_and_checks_round_trip(phone):
    assert len(CHECK) >= 6
    s = _state(phone)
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
