"""The Calendar's checker vocabulary: pure predicates over ``CalendarState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from datetime import date

from openmobile_core.sim.apps.calendar.state import (
    REMINDERS,
    REPEATS,
    WEEK_STARTS,
    CalendarState,
    Event,
    events_on,
)
from openmobile_core.sim.vocab import C, EntityKind, P, makes, same, spec, uses


def _named(s: CalendarState, title: str) -> list[Event]:
    return [e for e in s.events if same(e.title, title)]


ENTITIES = (EntityKind("event", "events (title)", lambda s: [(e.title,) for e in s.events]),)

_EVENT = uses("event", "title")

CHECKERS = (
    spec(
        "event_exists",
        "an event titled title is on day",
        lambda s, title, day: any(e.day.isoformat() == day for e in _named(s, title)),
        P("title"),
        P("day", "date"),
        entity=makes("event", "title"),
    ),
    spec(
        "event_at",
        "an event titled title starts on day at hour:minute (24-hour)",
        lambda s, title, day, hour, minute: any(
            e.day.isoformat() == day and e.start == hour * 60 + minute for e in _named(s, title)
        ),
        P("title"),
        P("day", "date"),
        P("hour", "int"),
        P("minute", "int"),
        entity=makes("event", "title"),
    ),
    spec(
        "event_absent",
        "no event is titled title",
        lambda s, title: not _named(s, title),
        P("title"),
        entity=_EVENT,
    ),
    spec(
        "event_duration_is",
        "the event lasts minutes",
        lambda s, title, minutes: any(e.duration == minutes for e in _named(s, title)),
        P("title"),
        P("minutes", "int"),
        entity=_EVENT,
    ),
    spec(
        "event_repeat_is",
        "the event repeats (none, daily, weekly, monthly, yearly)",
        lambda s, title, repeat: any(e.repeat == repeat for e in _named(s, title)),
        P("title"),
        C("repeat", REPEATS),
        entity=_EVENT,
    ),
    spec(
        "event_reminder_is",
        "the event reminds minutes before its start (-1 = no reminder)",
        lambda s, title, minutes: any(e.reminder == minutes for e in _named(s, title)),
        P("title"),
        C("minutes", REMINDERS),
        entity=_EVENT,
    ),
    spec(
        "event_location_is",
        "the event's location is location",
        lambda s, title, location: any(same(e.location, location) for e in _named(s, title)),
        P("title"),
        P("location"),
        entity=_EVENT,
    ),
    spec(
        "event_description_contains",
        "the event's description contains text",
        lambda s, title, text: any(text.strip().lower() in e.description.lower() for e in _named(s, title)),
        P("title"),
        P("text"),
        entity=_EVENT,
    ),
    spec(
        "events_on_date_count",
        "exactly n events occur on day (repeats included)",
        lambda s, day, n: len(events_on(s, date.fromisoformat(day))) == n,
        P("day", "date"),
        P("n", "int"),
    ),
    spec(
        "week_start_is", "the week starts on day", lambda s, day: s.week_start == day, C("day", WEEK_STARTS)
    ),
    spec("use_24h_is", "times use the 24-hour format or not", lambda s, on: s.use_24h == on, P("on", "bool")),
    spec(
        "default_reminder_is",
        "new events remind minutes before",
        lambda s, minutes: s.default_reminder == minutes,
        C("minutes", REMINDERS),
    ),
)
