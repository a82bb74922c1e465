"""The Calendar's state: typed events, recurrence, calendar arithmetic and formatting.

Only ASCII plus the middle dot is used in display strings: Pillow's bundled font has no en dash or
bullet glyphs.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import date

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


def ym(y: int, m: int) -> str:
    return f"{y}-{m:02d}"
