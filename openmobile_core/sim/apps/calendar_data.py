"""Data of the simulated Calendar: typed events, seeding, recurrence, formatting and checkers.

Kept apart from ``calendar.py`` (the screens) so both stay short. Only ASCII plus the middle dot
is used in display strings: Pillow's bundled font has no en dash or bullet glyphs.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from datetime import date, datetime, timedelta

from openmobile_core.sim import theme as T

REPEATS = ["none", "daily", "weekly", "monthly", "yearly"]
REPEAT_LABELS = {
    "none": "Does not repeat",
    "daily": "Daily",
    "weekly": "Weekly",
    "monthly": "Monthly",
    "yearly": "Yearly",
}
REMINDERS = [-1, 5, 10, 30, 60, 1440]
REMINDER_LABELS = {
    -1: "No reminder",
    5: "5 minutes before",
    10: "10 minutes before",
    30: "30 minutes before",
    60: "1 hour before",
    1440: "1 day before",
}
DURATIONS = [15, 30, 45, 60, 90, 120, 180, 240]
WEEK_STARTS = ["Sunday", "Monday", "Saturday"]
WEEKDAYS = T.WEEKDAY_NAMES
MONTHS = T.MONTH_NAMES

TITLES = [
    "Dentist appointment",
    "Team standup",
    "Lunch with Sarah",
    "Project review",
    "Yoga class",
    "Flight to Chicago",
    "Parent-teacher meeting",
    "Car service",
    "Book club",
    "Quarterly planning",
    "1:1 with manager",
    "Doctor checkup",
    "Emma's birthday party",
    "Gym session",
    "Coffee with Mark",
    "Design sync",
    "Haircut",
    "Piano lesson",
    "Team offsite",
    "Grocery pickup",
    "Sprint retrospective",
    "Client call with Acme",
    "Movie night",
    "Soccer practice",
    "Budget meeting",
    "Interview: backend role",
    "Vet appointment",
    "Farmers market",
    "Dinner with parents",
    "Talk rehearsal",
    "Kotlin webinar",
    "Date night",
    "Volunteer shift",
    "Plumber visit",
    "Board game night",
    "Marathon training",
    "Tax consultation",
    "Photography workshop",
    "Anniversary dinner",
    "Wine tasting",
    "School pickup",
    "Hackathon kickoff",
]
LOCATIONS = [
    "Conference room B",
    "City Dental Clinic",
    "Blue Bottle Coffee",
    "Downtown Gym",
    "Online (Google Meet)",
    "Online (Zoom)",
    "Central Library",
    "O'Hare Airport",
    "Lincoln Elementary",
    "Main Street Auto",
    "Riverside Park",
    "Home",
    "Office, 4th floor",
    "Green Leaf Bistro",
    "Community Center",
]
DESCRIPTIONS = [
    "Bring the printed agenda.",
    "Remember to confirm the booking the day before.",
    "Discuss the Q4 roadmap and open hiring questions.",
    "Pack the charger and the boarding pass.",
    "Ask about the new insurance forms.",
    "Prepare the slides and a short demo.",
    "Pick up a gift on the way.",
    "Weekly sync, keep it under 30 minutes.",
    "Bring yoga mat and water bottle.",
    "Review last sprint's action items first.",
    "Parking is available behind the building.",
    "Call ahead if running late.",
]


@dataclass
class Event:
    id: int
    title: str
    day: date
    start: int  # minutes after midnight
    duration: int  # minutes
    description: str = ""
    location: str = ""
    repeat: str = "none"
    reminder: int = -1  # minutes before the start; -1 = none


@dataclass
class CalendarState:
    events: list[Event]
    next_id: int
    week_start: str = "Sunday"
    use_24h: bool = False
    default_reminder: int = 10


def seed_state(rng: random.Random, now: datetime) -> CalendarState:
    today = now.date()
    n = rng.randint(24, 36)
    titles = rng.sample(TITLES, n)
    events = []
    for i, title in enumerate(titles):
        if i < 3:
            offset = 0
        elif i < 6:
            offset = i - 2
        else:
            offset = rng.randint(-25, 45)
        roll = rng.random()
        repeat = (
            "weekly" if roll < 0.12 else "monthly" if roll < 0.16 else "yearly" if roll < 0.19 else "none"
        )
        events.append(
            Event(
                id=i + 1,
                title=title,
                day=today + timedelta(days=offset),
                start=rng.randrange(7 * 60, 20 * 60 + 1, 15),
                duration=rng.choice([30, 45, 60, 60, 60, 90, 120]),
                description=rng.choice(DESCRIPTIONS) if rng.random() < 0.6 else "",
                location=rng.choice(LOCATIONS) if rng.random() < 0.7 else "",
                repeat=repeat,
                reminder=rng.choice(REMINDERS),
            )
        )
    return CalendarState(
        events=events,
        next_id=n + 1,
        week_start=rng.choice(["Sunday", "Sunday", "Monday"]),
        use_24h=rng.random() < 0.3,
        default_reminder=rng.choice([10, 10, 30, 60]),
    )


# recurrence -------------------------------------------------------------------------------------
def occurs_on(ev: Event, d: date) -> bool:
    if d < ev.day:
        return False
    if ev.repeat == "daily":
        return True
    if ev.repeat == "weekly":
        return (d - ev.day).days % 7 == 0
    if ev.repeat == "monthly":
        return d.day == ev.day.day
    if ev.repeat == "yearly":
        return (d.month, d.day) == (ev.day.month, ev.day.day)
    return d == ev.day


def events_on(s: CalendarState, d: date) -> list[Event]:
    return sorted((e for e in s.events if occurs_on(e, d)), key=lambda e: (e.start, e.title.lower(), e.id))


def find(s: CalendarState, event_id: int | None) -> Event | None:
    return next((e for e in s.events if e.id == event_id), None)


# calendar arithmetic ----------------------------------------------------------------------------
def days_in_month(y: int, m: int) -> int:
    nxt = date(y + (m == 12), m % 12 + 1, 1)
    return (nxt - date(y, m, 1)).days


def add_months(y: int, m: int, delta: int) -> tuple[int, int]:
    k = y * 12 + (m - 1) + delta
    return k // 12, k % 12 + 1


def month_cells(y: int, m: int, week_start: str) -> list[date | None]:
    """42 cells (6 weeks) of the month grid; days of other months are ``None``."""
    first = date(y, m, 1)
    lead = (first.weekday() - WEEKDAYS.index(week_start)) % 7
    cells: list[date | None] = [None] * lead
    cells += [date(y, m, d) for d in range(1, days_in_month(y, m) + 1)]
    return cells + [None] * (42 - len(cells))


def weekday_names(week_start: str) -> list[str]:
    i = WEEKDAYS.index(week_start)
    return [WEEKDAYS[(i + k) % 7][:3] for k in range(7)]


# formatting -------------------------------------------------------------------------------------
def fmt_time(minutes: int, h24: bool) -> str:
    h, m = divmod(minutes % 1440, 60)
    if h24:
        return f"{h:02d}:{m:02d}"
    return f"{(h % 12) or 12}:{m:02d} {'AM' if h < 12 else 'PM'}"


def fmt_span(ev: Event, h24: bool) -> str:
    return f"{fmt_time(ev.start, h24)} - {fmt_time(ev.start + ev.duration, h24)}"


def fmt_duration(minutes: int) -> str:
    h, m = divmod(minutes, 60)
    if not h:
        return f"{m} min"
    return f"{h} h" + (f" {m} min" if m else "")


def fmt_long(d: date) -> str:
    return f"{WEEKDAYS[d.weekday()]}, {MONTHS[d.month - 1]} {d.day}, {d.year}"


def fmt_short(d: date) -> str:
    return f"{WEEKDAYS[d.weekday()][:3]}, {MONTHS[d.month - 1][:3]} {d.day}"


def wrap(text: str, size: int, width: int) -> str:
    """Greedy word wrap to ``width`` pixels (the renderer only breaks lines at newlines)."""
    return "\n".join(T.wrap(text, size, width))


# checkers ---------------------------------------------------------------------------------------
def _same(a: str, b: str) -> bool:
    return a.strip().lower() == b.strip().lower()


def _named(s: CalendarState, title: str) -> list[Event]:
    return [e for e in s.events if _same(e.title, title)]


def checkers() -> dict[str, Callable[..., bool]]:
    return {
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


def ym(y: int, m: int) -> str:
    return f"{y}-{m:02d}"
