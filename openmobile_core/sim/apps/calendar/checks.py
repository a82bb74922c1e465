"""The Calendar's checkers: pure predicates over ``CalendarState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable
from datetime import date

from openmobile_core.sim.apps.calendar.state import CalendarState, Event, events_on


def _same(a: str, b: str) -> bool:
    return a.strip().lower() == b.strip().lower()


def _named(s: CalendarState, title: str) -> list[Event]:
    return [e for e in s.events if _same(e.title, title)]


CHECKERS: dict[str, Callable[..., bool]] = {
    "event_exists": lambda s, title, day: any(e.day.isoformat() == day for e in _named(s, title)),
    "event_at": lambda s, title, day, hour, minute: any(
        e.day.isoformat() == day and e.start == hour * 60 + minute for e in _named(s, title)
    ),
    "event_absent": lambda s, title: not _named(s, title),
    "event_duration_is": lambda s, title, minutes: any(e.duration == minutes for e in _named(s, title)),
    "event_repeat_is": lambda s, title, repeat: any(e.repeat == repeat for e in _named(s, title)),
    "event_reminder_is": lambda s, title, minutes: any(e.reminder == minutes for e in _named(s, title)),
    "event_location_is": lambda s, title, location: any(
        _same(e.location, location) for e in _named(s, title)
    ),
    "event_description_contains": lambda s, title, text: any(
        text.strip().lower() in e.description.lower() for e in _named(s, title)
    ),
    "events_on_date_count": lambda s, day, n: len(events_on(s, date.fromisoformat(day))) == n,
    "week_start_is": lambda s, day: s.week_start == day,
    "use_24h_is": lambda s, on: s.use_24h == on,
    "default_reminder_is": lambda s, minutes: s.default_reminder == minutes,
}
