"""The simulated Calendar: month grid, day view, event CRUD through taps and typing, pickers, search."""

from __future__ import annotations

from datetime import date

import pytest

from openmobile_core.sim.apps.calendar import CalendarApp
from openmobile_core.sim.apps.calendar.state import Event, occurs_on
from openmobile_core.sim.apps.launcher import Launcher
from openmobile_core.sim.phone import Phone
from tests.sim_driver import SimDriver

PKG = "com.simplemobiletools.calendar.pro"
APP = CalendarApp()


def _phone(seed: int = 0, *, h24: bool = True) -> Phone:
    phone = Phone(seed=seed, apps=[Launcher(), APP])
    phone.app_state(PKG).use_24h = h24
    phone.launch(PKG)
    return phone


def _template(d: SimDriver) -> str:
    return d.phone.frame().screen.template_id


def _swipe_picker(d: SimDriver, rid: str, steps: int) -> None:
    for _ in range(abs(steps)):
        x, y = d.get(rid=rid).bounds.center
        d.phone.swipe(x, y + 60, x, y - 60) if steps > 0 else d.phone.swipe(x, y - 60, x, y + 60)


def test_seeded_events_around_the_phone_date():
    s = Phone(seed=0, apps=[Launcher(), APP]).app_state(PKG)
    assert 15 <= len(s.events) <= 40
    assert len({e.title for e in s.events}) == len(s.events)
    assert any(e.day == date(2026, 10, 15) for e in s.events)
    other = Phone(seed=1, apps=[Launcher(), APP]).app_state(PKG)
    assert [e.title for e in other.events] != [e.title for e in s.events]


def test_month_grid_navigation_and_go_to_today():
    phone = _phone()
    d = SimDriver(phone, PKG)
    assert phone.frame().state_id == "calendar.month#2026-10"
    assert any(e.text == "October 2026" for e in d.elements())
    cells = d.find_all(rid="day_cell")
    assert len(cells) == 31 and [c.text for c in cells if c.selected] == ["15"]
    d.tap("Next month")
    d.tap("Next month")
    assert phone.frame().state_id == "calendar.month#2026-12"
    assert any(e.text == "December 2026" for e in d.elements())
    d.tap("Previous month")
    assert phone.frame().state_id == "calendar.month#2026-11"
    d.tap("More options")
    assert _template(d) == "calendar.menu"
    d.tap("Go to today")
    assert phone.frame().state_id == "calendar.month#2026-10"


def test_day_view_lists_events_and_steps_days():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("15")
    assert _template(d) == "calendar.day"
    titles = [e.text for e in d.find_all(rid="title") if e.text]
    today = [e.title for e in d.state().events if occurs_on(e, date(2026, 10, 15))]
    assert sorted(titles[1:]) == sorted(today)  # [0] is the app bar title
    d.tap("Next day")
    assert any(e.text == "Friday, October 16, 2026" for e in d.elements())


def test_create_event_with_pickers_and_dialogs():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("New event")
    assert phone.frame().state_id == "calendar.edit"
    d.type_into("event_title", "Team lunch", submit=True)
    d.type_into("event_location", "Green Leaf Bistro", submit=True)
    d.tap("Date")
    assert _template(d) == "calendar.date_picker"
    _swipe_picker(d, "day_picker", 5)  # 15 -> 20
    d.tap("Nov")  # the month below the selected one
    d.tap("OK")
    d.tap("Start time")
    assert phone.frame().state_id == "calendar.time_picker#24h"
    _swipe_picker(d, "hour_picker", 2)  # 10 -> 12
    _swipe_picker(d, "minute_picker", 6)  # 00 -> 30
    d.tap("OK")
    d.tap("Duration")
    d.tap("1 h 30 min")
    d.tap("Repeat")
    d.tap("Weekly")
    d.tap("Reminder")
    d.tap("1 hour before")
    assert not d.check("event_exists", "Team lunch", "2026-11-20")
    d.tap("Save")
    assert _template(d) == "calendar.month"
    assert d.check("event_exists", "Team lunch", "2026-11-20")
    assert d.check("event_at", "Team lunch", "2026-11-20", 12, 30)
    assert d.check("event_duration_is", "Team lunch", 90)
    assert d.check("event_repeat_is", "Team lunch", "weekly")
    assert d.check("event_reminder_is", "Team lunch", 60)
    assert d.check("event_location_is", "Team lunch", "green leaf bistro")
    assert d.check(
        "events_on_date_count",
        "2026-11-27",
        1
        + len([e for e in d.state().events if e.title != "Team lunch" and occurs_on(e, date(2026, 11, 27))]),
    )


def test_cancelled_picker_and_empty_title_change_nothing():
    phone = _phone()
    d = SimDriver(phone, PKG)
    n = len(d.state().events)
    d.tap("New event")
    d.tap("Date")
    _swipe_picker(d, "day_picker", 3)
    d.tap("Cancel")
    assert any(e.text == "Thursday, October 15, 2026" for e in d.elements())
    d.tap("Save")  # no title: stays on the form
    assert _template(d) == "calendar.edit" and len(d.state().events) == n
    phone.press_key("back")
    assert len(d.state().events) == n


def test_edit_event_updates_title_and_description():
    phone = _phone()
    d = SimDriver(phone, PKG)
    s = d.state()
    first = sorted((e for e in s.events if occurs_on(e, date(2026, 10, 15))), key=lambda e: e.start)[0]
    old = first.title
    d.tap("15")
    d.tap(old)
    assert _template(d) == "calendar.event"
    d.tap("Edit")
    assert d.find_all(rid="event_title")[0].text == old  # prefilled
    d.type_into("event_title", "Renamed meeting", submit=True)
    d.type_into("event_description", "Bring the slides", submit=True)
    d.tap("Save")
    assert _template(d) == "calendar.event"
    assert d.find_all(rid="detail_title")[0].text == "Renamed meeting"
    assert d.check("event_absent", old)
    assert d.check("event_description_contains", "Renamed meeting", "slides")
    assert d.check("event_exists", "Renamed meeting", "2026-10-15")


def test_delete_event_with_confirmation():
    phone = _phone()
    d = SimDriver(phone, PKG)
    s = d.state()
    title = next(e.title for e in s.events if e.day == date(2026, 10, 15))
    d.tap("15")
    d.tap(title)
    d.tap("Delete")
    assert _template(d) == "calendar.delete"
    d.tap("CANCEL")
    assert not d.check("event_absent", title)
    d.tap("Delete")
    d.tap("DELETE")
    assert d.check("event_absent", title)
    assert _template(d) == "calendar.day"
    assert title not in [e.text for e in d.elements()]


def test_search_filters_and_list_scrolls():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("Search")
    everything = [e.text for e in d.find_all(rid="title")][1:]
    results = d.find_all(rid="results")[0]
    assert results.scrollable
    phone.swipe(540, 1900, 540, 700)
    after = [e.text for e in d.find_all(rid="title")][1:]
    assert set(after) - set(everything)  # scrolling reveals more events
    s = d.state()
    word = s.events[0].title.split()[0]
    d.type_into("search_field", word.lower(), submit=True)
    hits = [e.text for e in d.find_all(rid="title")][1:]
    assert hits and all(word.lower() in t.lower() for t in hits)
    d.type_into("search_field", "zzzz", submit=True)
    assert phone.frame().state_id == "calendar.search#none"
    d.tap("Clear search")
    assert phone.frame().state_id == "calendar.search"


def test_settings_week_start_24h_and_default_reminder():
    phone = _phone(h24=False)
    d = SimDriver(phone, PKG)
    d.tap("More options")
    d.tap("Settings")
    assert _template(d) == "calendar.settings"
    d.tap("Use 24-hour time format")
    assert d.check("use_24h_is", True)
    d.tap("Week starts on")
    d.tap("Monday")
    assert d.check("week_start_is", "Monday")
    d.tap("Default reminder")
    d.tap("1 day before")
    assert d.check("default_reminder_is", 1440)
    phone.press_key("back")
    assert [e.text for e in d.find_all(rid="weekday")][0] == "Mon"
    d.tap("New event")
    assert any(e.text == "1 day before" for e in d.elements())
    assert any(e.text == "10:00" for e in d.elements())


@pytest.mark.parametrize(
    ("repeat", "day", "expected"),
    [
        ("none", date(2026, 10, 22), False),
        ("weekly", date(2026, 10, 22), True),
        ("weekly", date(2026, 10, 8), False),
        ("monthly", date(2026, 11, 15), True),
        ("yearly", date(2027, 10, 15), True),
        ("daily", date(2026, 10, 16), True),
    ],
)
def test_recurrence(repeat, day, expected):
    ev = Event(1, "x", date(2026, 10, 15), 600, 60, repeat=repeat)
    assert occurs_on(ev, day) is expected


def test_same_actions_same_bytes():
    def run() -> tuple[bytes, str]:
        phone = _phone(seed=4)
        d = SimDriver(phone, PKG)
        d.tap("New event")
        d.type_into("event_title", "Standup", submit=True)
        d.tap("Save")
        d.tap("Next month")
        return phone.screenshot(), phone.hierarchy()

    assert run() == run()
