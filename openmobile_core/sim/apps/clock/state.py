"""Clock's typed state, its fixed choices (cities, sounds, styles) and the time arithmetic on it.

Every time shown is derived from the phone's simulated clock (``Ctx.now()``): world clocks add a
fixed UTC offset, the timer and the stopwatch keep the simulated instant they were started at.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timedelta

from openmobile_core.sim import theme as T

# (city, country, UTC offset in minutes on 2026-10-15: northern summer time, southern summer time)
CITIES: list[tuple[str, str, int]] = [
    ("Amsterdam", "Netherlands", 120),
    ("Anchorage", "United States", -480),
    ("Auckland", "New Zealand", 780),
    ("Bangkok", "Thailand", 420),
    ("Beijing", "China", 480),
    ("Berlin", "Germany", 120),
    ("Buenos Aires", "Argentina", -180),
    ("Cairo", "Egypt", 180),
    ("Chicago", "United States", -300),
    ("Denver", "United States", -360),
    ("Dubai", "United Arab Emirates", 240),
    ("Hong Kong", "China", 480),
    ("Honolulu", "United States", -600),
    ("Istanbul", "Turkey", 180),
    ("Jakarta", "Indonesia", 420),
    ("Johannesburg", "South Africa", 120),
    ("Kathmandu", "Nepal", 345),
    ("Lagos", "Nigeria", 60),
    ("London", "United Kingdom", 60),
    ("Los Angeles", "United States", -420),
    ("Madrid", "Spain", 120),
    ("Mexico City", "Mexico", -360),
    ("Moscow", "Russia", 180),
    ("Mumbai", "India", 330),
    ("New York", "United States", -240),
    ("Paris", "France", 120),
    ("Reykjavik", "Iceland", 0),
    ("Rome", "Italy", 120),
    ("Sao Paulo", "Brazil", -180),
    ("Seoul", "South Korea", 540),
    ("Singapore", "Singapore", 480),
    ("Sydney", "Australia", 660),
    ("Tokyo", "Japan", 540),
    ("Toronto", "Canada", -240),
    ("Vancouver", "Canada", -420),
]
HOME_ZONES = [
    "Honolulu",
    "Los Angeles",
    "Denver",
    "Chicago",
    "New York",
    "Sao Paulo",
    "London",
    "Paris",
    "Dubai",
    "Mumbai",
    "Singapore",
    "Tokyo",
]
DAYS = ["Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun"]
DAY_NAMES = T.WEEKDAY_NAMES
SOUNDS = [
    "Silent",
    "Bright Morning",
    "Cuckoo Clock",
    "Early Twilight",
    "Gentle Breeze",
    "Homecoming",
    "Sunshower",
    "Argon",
    "Oxygen",
]
STYLES = ["Analog", "Digital"]
SNOOZE_MINUTES = [1, 5, 10, 15, 20, 25, 30]
TABS = ["alarm", "clock", "timer", "stopwatch"]
TAB_LABELS = ["Alarm", "Clock", "Timer", "Stopwatch"]


@dataclass
class Alarm:
    id: int
    hour: int  # 0..23
    minute: int
    days: list[int] = field(default_factory=list)  # 0 = Monday .. 6 = Sunday; empty = not repeating
    label: str = ""
    enabled: bool = True
    vibrate: bool = True
    sound: str = "Bright Morning"


@dataclass
class ClockState:
    alarms: list[Alarm]
    cities: list[str]  # world clocks, in the order they were added
    device_city: str  # the phone's own time zone: ``Ctx.now()`` is local time there
    home_city: str
    next_id: int
    tab: str = "alarm"
    style: str = "Digital"
    show_seconds: bool = False
    auto_home: bool = True
    use_24h: bool = False
    snooze: int = 10  # minutes
    alarm_volume: int = 7  # 0..10
    gradual: bool = False
    timer_h: int = 0  # the duration set on the pickers
    timer_m: int = 5
    timer_s: int = 0
    timer_total: int = 0  # seconds of the active timer; 0 = no timer started
    timer_remaining: int = 0  # seconds left when last started or paused
    timer_since: datetime | None = None  # simulated instant the timer last resumed (None = paused)
    sw_accum: int = 0  # stopwatch seconds banked before the current run
    sw_since: datetime | None = None  # simulated instant the stopwatch started (None = stopped)
    laps: list[int] = field(default_factory=list)  # elapsed seconds at each lap
    feedback: list[str] = field(default_factory=list)


# formatting -------------------------------------------------------------------------------------
def fmt_time(hour: int, minute: int, use_24h: bool, second: int | None = None) -> str:
    sec = f":{second:02d}" if second is not None else ""
    if use_24h:
        return f"{hour:02d}:{minute:02d}{sec}"
    return f"{hour % 12 or 12}:{minute:02d}{sec} {'AM' if hour < 12 else 'PM'}"


def fmt_offset(minutes: int) -> str:
    if minutes == 0:
        return "GMT"
    h, m = divmod(abs(minutes), 60)
    return f"GMT{'+' if minutes > 0 else '-'}{h}" + (f":{m:02d}" if m else "")


def fmt_duration(seconds: int) -> str:
    h, rest = divmod(max(0, seconds), 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


def fmt_stopwatch(seconds: int) -> str:
    return fmt_duration(seconds) + ".00"


def offset_of(city: str) -> int:
    return next((c[2] for c in CITIES if c[0] == city), 0)


def country_of(city: str) -> str:
    return next((c[1] for c in CITIES if c[0] == city), "")


def city_time(now: datetime, device_city: str, city: str) -> datetime:
    return now + timedelta(minutes=offset_of(city) - offset_of(device_city))


def city_summary(now: datetime, device_city: str, city: str) -> str:
    """'Tomorrow, 6 hr ahead' relative to the phone's own time zone."""
    diff = offset_of(city) - offset_of(device_city)
    there = city_time(now, device_city, city)
    delta = (there.date() - now.date()).days
    day = "Today" if delta == 0 else ("Tomorrow" if delta > 0 else "Yesterday")
    if diff == 0:
        return f"{day}, same time"
    h, m = divmod(abs(diff), 60)
    span = f"{h} hr" + (f" {m} min" if m else "")
    return f"{day}, {span} {'ahead' if diff > 0 else 'behind'}"


def minutes_until(alarm: Alarm, now: datetime) -> int:
    """Minutes from ``now`` to the alarm's next ring (repeat days honoured)."""
    base = now.replace(second=0, microsecond=0)
    for d in range(8):
        t = (base + timedelta(days=d)).replace(hour=alarm.hour, minute=alarm.minute)
        if t > now and (not alarm.days or t.weekday() in alarm.days):
            return int((t - now).total_seconds() // 60)
    return 7 * 24 * 60


def schedule(alarm: Alarm, now: datetime) -> str:
    if not alarm.days:
        later_today = (alarm.hour, alarm.minute) > (now.hour, now.minute)
        return "Today" if later_today else "Tomorrow"
    if alarm.days == list(range(7)):
        return "Every day"
    if alarm.days == [0, 1, 2, 3, 4]:
        return "Weekdays"
    if alarm.days == [5, 6]:
        return "Weekends"
    return ", ".join(DAYS[d] for d in alarm.days)


def rings_in(alarm: Alarm, now: datetime) -> str:
    if not alarm.enabled:
        return "Alarm is off"
    total = minutes_until(alarm, now)
    d, rest = divmod(total, 24 * 60)
    h, m = divmod(rest, 60)
    parts = ([f"{d} day" + ("s" if d > 1 else "")] if d else []) + ([f"{h} hr"] if h else []) + [f"{m} min"]
    return "Rings in " + " ".join(parts)


# timer and stopwatch ----------------------------------------------------------------------------
def timer_left(s: ClockState, now: datetime) -> int:
    if s.timer_since is None:
        return s.timer_remaining
    return max(0, s.timer_remaining - int((now - s.timer_since).total_seconds()))


def stopwatch_elapsed(s: ClockState, now: datetime) -> int:
    if s.sw_since is None:
        return s.sw_accum
    return s.sw_accum + int((now - s.sw_since).total_seconds())


def find_alarm(s: ClockState, aid: int | None) -> Alarm | None:
    return next((a for a in s.alarms if a.id == aid), None)


def alarms_at(s: ClockState, hour: int, minute: int) -> list[Alarm]:
    return [a for a in s.alarms if a.hour == hour and a.minute == minute]
