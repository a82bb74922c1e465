"""Offline task recipes for the Calendar: creating, moving, deleting and detailing events, settings, lookups."""

from __future__ import annotations

from datetime import timedelta

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, hhmm, nice_day, q, recipe
from openmobile_core.sim.apps.calendar.state import REMINDER_LABELS, WEEK_STARTS, events_on

_NEW_EVENTS = [
    ("Dentist appointment", "Smile Dental"),
    ("Quarterly planning", "Room 4B"),
    ("Yoga class", "Riverside Studio"),
    ("Parent-teacher meeting", "Lincoln Elementary"),
    ("Car service", "Main Street Garage"),
    ("Birthday dinner for Sam", "Luigi's Trattoria"),
]
_NOTES = [
    "Bring the printed agenda",
    "Ask about the invoice",
    "Pick up flowers on the way",
    "Call ahead to confirm",
]


def _titles(c: RecipeCtx) -> list[str]:
    seen: dict[str, int] = {}
    for e in c.state.events:
        seen[e.title.lower()] = seen.get(e.title.lower(), 0) + 1
    return [e.title for e in c.state.events if seen[e.title.lower()] == 1]


@recipe("calendar.create", "event", "new event", "add", "create", "schedule")
def create(c: RecipeCtx) -> Draft | None:
    taken = {t.lower() for t in _titles(c)}
    title, place = c.pick([e for e in _NEW_EVENTS if e[0].lower() not in taken])
    day = c.today + timedelta(days=c.rng.randrange(1, 14))
    hour, minute = c.pick([(9, 0), (10, 30), (14, 0), (16, 30), (18, 0)])
    minutes = c.pick([30, 60, 90])
    return Draft(
        f"Create a calendar event {q(title)} on {nice_day(day)} at {hhmm(hour, minute)} lasting {minutes} minutes"
        f" at {q(place)}.",
        "The event editor takes a title, date, time, duration and location.",
        (
            ("event_at", (title, day.isoformat(), hour, minute)),
            ("event_duration_is", (title, minutes)),
            ("event_location_is", (title, place)),
        ),
    )


@recipe("calendar.delete", "delete", "remove", "event")
def delete(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_titles(c))
    if title is None:
        return None
    return Draft(
        f"The {q(title)} event was cancelled; remove it from my calendar.",
        f"{title} is on the calendar.",
        (("event_absent", (title,)),),
    )


@recipe("calendar.move", "edit", "date", "time", "reschedule", "event")
def move(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_titles(c))
    if title is None:
        return None
    ev = next(e for e in c.state.events if e.title == title)
    day = ev.day + timedelta(days=c.rng.randrange(1, 8))
    hour = c.pick([h for h in (8, 11, 13, 15, 17) if h * 60 != ev.start])
    return Draft(
        f"Move {q(title)} to {nice_day(day)} at {hhmm(hour, 0)}.",
        "Opening an event lets the user change its date and start time.",
        (("event_at", (title, day.isoformat(), hour, 0)),),
    )


@recipe("calendar.recurring", "repeat", "reminder", "recurring", "event")
def recurring(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_titles(c))
    if title is None:
        return None
    ev = next(e for e in c.state.events if e.title == title)
    repeat = c.pick([r for r in ("weekly", "monthly") if r != ev.repeat])
    reminder = c.pick([m for m in (30, 60, 1440) if m != ev.reminder])
    return Draft(
        f"Make {q(title)} repeat {repeat} and remind me {REMINDER_LABELS[reminder].lower()} it starts.",
        "The event editor has repeat and reminder choices.",
        (("event_repeat_is", (title, repeat)), ("event_reminder_is", (title, reminder))),
    )


@recipe("calendar.details", "description", "location", "note", "event")
def details(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_titles(c))
    if title is None:
        return None
    note = c.pick(_NOTES)
    place = c.pick(["Conference room 2", "Home office", "City library", "Cafe Aroma"])
    return Draft(
        f"Add the note {q(note)} to the description of {q(title)} and set its location to {q(place)}.",
        "Events keep a description and a location.",
        (("event_description_contains", (title, note)), ("event_location_is", (title, place))),
    )


@recipe("calendar.preferences", "settings", "week", "24-hour", "start")
def preferences(c: RecipeCtx) -> Draft | None:
    start = c.pick([w for w in WEEK_STARTS if w != c.state.week_start])
    return Draft(
        f"Change the calendar settings so weeks start on {q(start)} and times use the "
        f"{'24-hour' if not c.state.use_24h else '12-hour'} format.",
        "Calendar settings hold the week start and the time format.",
        (("week_start_is", (start,)), ("use_24h_is", (not c.state.use_24h,))),
    )


@recipe("calendar.default_reminder", "settings", "reminder", "default", "notification")
def default_reminder(c: RecipeCtx) -> Draft | None:
    minutes = c.pick([m for m in (5, 30, 60) if m != c.state.default_reminder])
    return Draft(
        f"Have new calendar events remind me {REMINDER_LABELS[minutes].lower()} by default.",
        "The default reminder is a Calendar setting.",
        (("default_reminder_is", (minutes,)),),
    )


@recipe("calendar.ask_count", "day", "events", "agenda", "month", "week")
def ask_count(c: RecipeCtx) -> Draft | None:
    day = c.maybe_pick(sorted({e.day for e in c.state.events if e.day >= c.today}))
    if day is None:
        return None
    n = len(events_on(c.state, day))
    return Draft(
        f"How many events do I have on {nice_day(day)}? Answer with a single number.",
        "The day view lists every event of a day, repeats included.",
        (),
        str(n),
    )


@recipe("calendar.ask_time", "event", "time", "detail", "start")
def ask_time(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_titles(c))
    if title is None:
        return None
    ev = next(e for e in c.state.events if e.title == title)
    return Draft(
        f"On which date and at what time does {q(title)} start? Answer like 'March 3, 2026, 9:00 AM'.",
        "An event's detail page shows its date and start time.",
        (),
        f"{nice_day(ev.day)}, {hhmm(ev.start // 60, ev.start % 60)}",
    )


RECIPES = (create, delete, move, recurring, details, preferences, default_reminder, ask_count, ask_time)
