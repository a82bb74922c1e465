"""The simulated Calendar: month grid, day view, event CRUD through taps and typing, pickers, search."""

from __future__ import annotations

from datetime import date

import pytest

from openmobile_core.sim.apps.calendar import CalendarApp
from openmobile_core.sim.apps.calendar_data import Event, occurs_on
from openmobile_core.sim.apps.launcher import Launcher
from openmobile_core.sim.phone import Phone
from openmobile_core.ui.hierarchy import parse_hierarchy

PKG = "com.simplemobiletools.calendar.pro"
APP = CalendarApp()
CHECK = APP.checkers()


def _phone(seed: int = 0, *, h24: bool = True) -> Phone:
    phone = Phone(seed=seed, apps=[Launcher(), APP])
    phone.app_state(PKG).use_24h = h24
    phone.launch(PKG)
    return phone


def _els(phone: Phone):
    return parse_hierarchy(phone.hierarchy())


def _tap(phone: Phone, text: str, nth: int = 0) -> None:
    hits = [e for e in _els(phone) if e.text == text or e.content_desc == text]
    assert len(hits) > nth, f"no {text!r} on {phone.frame().state_id}"
    phone.tap(*hits[nth].bounds.center)


def _rid(phone: Phone, name: str):
    return [e for e in _els(phone) if e.resource_id == f"{PKG}:id/{name}"]


def _type(phone: Phone, field: str, text: str) -> None:
    phone.tap(*_rid(phone, field)[0].bounds.center)
    phone.clear_text()
    phone.type_text(text)
    phone.press_key("back")  # hide the keyboard


def _check(phone: Phone, name: str, *args) -> bool:
    return CHECK[name](phone.app_state(PKG), *args)


def _template(phone: Phone) -> str:
    return phone.frame().screen.template_id


def _swipe_picker(phone: Phone, rid: str, steps: int) -> None:
    for _ in range(abs(steps)):
        b = _rid(phone, rid)[0].bounds
        x, y = b.center
        phone.swipe(x, y + 60, x, y - 60) if steps > 0 else phone.swipe(x, y - 60, x, y + 60)


def test_seeded_events_around_the_phone_date():
    s = Phone(seed=0, apps=[Launcher(), APP]).app_state(PKG)
    assert 15 <= len(s.events) <= 40
    assert len({e.title for e in s.events}) == len(s.events)
    assert any(e.day == date(2026, 10, 15) for e in s.events)
    other = Phone(seed=1, apps=[Launcher(), APP]).app_state(PKG)
    assert [e.title for e in other.events] != [e.title for e in s.events]


def test_month_grid_navigation_and_go_to_today():
    phone = _phone()
    assert phone.frame().state_id == "calendar.month#2026-10"
    assert any(e.text == "October 2026" for e in _els(phone))
    cells = _rid(phone, "day_cell")
    assert len(cells) == 31 and [c.text for c in cells if c.selected] == ["15"]
    _tap(phone, "Next month")
    _tap(phone, "Next month")
    assert phone.frame().state_id == "calendar.month#2026-12"
    assert any(e.text == "December 2026" for e in _els(phone))
    _tap(phone, "Previous month")
    assert phone.frame().state_id == "calendar.month#2026-11"
    _tap(phone, "More options")
    assert _template(phone) == "calendar.menu"
    _tap(phone, "Go to today")
    assert phone.frame().state_id == "calendar.month#2026-10"


def test_day_view_lists_events_and_steps_days():
    phone = _phone()
    _tap(phone, "15")
    assert _template(phone) == "calendar.day"
    titles = [e.text for e in _rid(phone, "title") if e.text]
    today = [e.title for e in phone.app_state(PKG).events if occurs_on(e, date(2026, 10, 15))]
    assert sorted(titles[1:]) == sorted(today)  # [0] is the app bar title
    _tap(phone, "Next day")
    assert any(e.text == "Friday, October 16, 2026" for e in _els(phone))


def test_create_event_with_pickers_and_dialogs():
    phone = _phone()
    _tap(phone, "New event")
    assert phone.frame().state_id == "calendar.edit"
    _type(phone, "event_title", "Team lunch")
    _type(phone, "event_location", "Green Leaf Bistro")
    _tap(phone, "Date")
    assert _template(phone) == "calendar.date_picker"
    _swipe_picker(phone, "day_picker", 5)  # 15 -> 20
    _tap(phone, "Nov")  # the month below the selected one
    _tap(phone, "OK")
    _tap(phone, "Start time")
    assert phone.frame().state_id == "calendar.time_picker#24h"
    _swipe_picker(phone, "hour_picker", 2)  # 10 -> 12
    _swipe_picker(phone, "minute_picker", 6)  # 00 -> 30
    _tap(phone, "OK")
    _tap(phone, "Duration")
    _tap(phone, "1 h 30 min")
    _tap(phone, "Repeat")
    _tap(phone, "Weekly")
    _tap(phone, "Reminder")
    _tap(phone, "1 hour before")
    assert not _check(phone, "event_exists", "Team lunch", "2026-11-20")
    _tap(phone, "Save")
    assert _template(phone) == "calendar.month"
    assert _check(phone, "event_exists", "Team lunch", "2026-11-20")
    assert _check(phone, "event_at", "Team lunch", "2026-11-20", 12, 30)
    assert _check(phone, "event_duration_is", "Team lunch", 90)
    assert _check(phone, "event_repeat_is", "Team lunch", "weekly")
    assert _check(phone, "event_reminder_is", "Team lunch", 60)
    assert _check(phone, "event_location_is", "Team lunch", "green leaf bistro")
    assert _check(
        phone,
        "events_on_date_count",
        "2026-11-27",
        1
        + len(
            [
                e
                for e in phone.app_state(PKG).events
                if e.title != "Team lunch" and occurs_on(e, date(2026, 11, 27))
            ]
        ),
    )


def test_cancelled_picker_and_empty_title_change_nothing():
    phone = _phone()
    n = len(phone.app_state(PKG).events)
    _tap(phone, "New event")
    _tap(phone, "Date")
    _swipe_picker(phone, "day_picker", 3)
    _tap(phone, "Cancel")
    assert any(e.text == "Thursday, October 15, 2026" for e in _els(phone))
    _tap(phone, "Save")  # no title: stays on the form
    assert _template(phone) == "calendar.edit" and len(phone.app_state(PKG).events) == n
    phone.press_key("back")
    assert len(phone.app_state(PKG).events) == n


def test_edit_event_updates_title_and_description():
    phone = _phone()
    s = phone.app_state(PKG)
    first = sorted((e for e in s.events if occurs_on(e, date(2026, 10, 15))), key=lambda e: e.start)[0]
    old = first.title
    _tap(phone, "15")
    _tap(phone, old)
    assert _template(phone) == "calendar.event"
    _tap(phone, "Edit")
    assert _rid(phone, "event_title")[0].text == old  # prefilled
    _type(phone, "event_title", "Renamed meeting")
    _type(phone, "event_description", "Bring the slides")
    _tap(phone, "Save")
    assert _template(phone) == "calendar.event"
    assert _rid(phone, "detail_title")[0].text == "Renamed meeting"
    assert _check(phone, "event_absent", old)
    assert _check(phone, "event_description_contains", "Renamed meeting", "slides")
    assert _check(phone, "event_exists", "Renamed meeting", "2026-10-15")


def test_delete_event_with_confirmation():
    phone = _phone()
    s = phone.app_state(PKG)
    title = next(e.title for e in s.events if e.day == date(2026, 10, 15))
    _tap(phone, "15")
    _tap(phone, title)
    _tap(phone, "Delete")
    assert _template(phone) == "calendar.delete"
    _tap(phone, "CANCEL")
    assert not _check(phone, "event_absent", title)
    _tap(phone, "Delete")
    _tap(phone, "DELETE")
    assert _check(phone, "event_absent", title)
    assert _template(phone) == "calendar.day"
    assert title not in [e.text for e in _els(phone)]


def test_search_filters_and_list_scrolls():
    phone = _phone()
    _tap(phone, "Search")
    everything = [e.text for e in _rid(phone, "title")][1:]
    results = _rid(phone, "results")[0]
    assert results.scrollable
    phone.swipe(540, 1900, 540, 700)
    after = [e.text for e in _rid(phone, "title")][1:]
    assert set(after) - set(everything)  # scrolling reveals more events
    s = phone.app_state(PKG)
    word = s.events[0].title.split()[0]
    _type(phone, "search_field", word.lower())
    hits = [e.text for e in _rid(phone, "title")][1:]
    assert hits and all(word.lower() in t.lower() for t in hits)
    _type(phone, "search_field", "zzzz")
    assert phone.frame().state_id == "calendar.search#none"
    _tap(phone, "Clear search")
    assert phone.frame().state_id == "calendar.search"


def test_settings_week_start_24h_and_default_reminder():
    phone = _phone(h24=False)
    _tap(phone, "More options")
    _tap(phone, "Settings")
    assert _template(phone) == "calendar.settings"
    _tap(phone, "Use 24-hour time format")
    assert _check(phone, "use_24h_is", True)
    _tap(phone, "Week starts on")
    _tap(phone, "Monday")
    assert _check(phone, "week_start_is", "Monday")
    _tap(phone, "Default reminder")
    _tap(phone, "1 day before")
    assert _check(phone, "default_reminder_is", 1440)
    phone.press_key("back")
    assert [e.text for e in _rid(phone, "weekday")][0] == "Mon"
    _tap(phone, "New event")
    assert any(e.text == "1 day before" for e in _els(phone))
    assert any(e.text == "10:00" for e in _els(phone))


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
        _tap(phone, "New event")
        _type(phone, "event_title", "Standup")
        _tap(phone, "Save")
        _tap(phone, "Next month")
        return phone.screenshot(), phone.hierarchy()

    assert run() == run()
