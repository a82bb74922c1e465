"""Clock's checker vocabulary: pure predicates over ``ClockState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

import openmobile_core.sim.apps.clock.state as D
from openmobile_core.sim.vocab import C, EntityKind, P, makes, spec, uses


def _day_set(names: list[str]) -> list[int]:
    return sorted(D.DAYS.index(n[:3].title()) for n in names if n[:3].title() in D.DAYS)


ENTITIES = (
    EntityKind("alarm", "alarms (hour, minute; 24-hour)", lambda s: [(a.hour, a.minute) for a in s.alarms]),
    EntityKind("world_clock", "world clocks (city)", lambda s: [(c,) for c in s.cities]),
)

_ALARM = uses("alarm", "hour", "minute")
_HM = (P("hour", "int"), P("minute", "int"))
_CITIES = [c for c, _, _ in D.CITIES]

CHECKERS = (
    spec(
        "alarm_exists",
        "an alarm is set for hour:minute (24-hour)",
        lambda s, hour, minute: bool(D.alarms_at(s, hour, minute)),
        *_HM,
        entity=makes("alarm", "hour", "minute"),
    ),
    spec(
        "alarm_absent",
        "no alarm at hour:minute",
        lambda s, hour, minute: not D.alarms_at(s, hour, minute),
        *_HM,
        entity=_ALARM,
    ),
    spec(
        "alarm_enabled",
        "the alarm at hour:minute is switched on",
        lambda s, hour, minute: any(a.enabled for a in D.alarms_at(s, hour, minute)),
        *_HM,
        entity=_ALARM,
    ),
    spec(
        "alarm_disabled",
        "the alarm at hour:minute exists and is switched off",
        lambda s, hour, minute: (
            bool(D.alarms_at(s, hour, minute)) and not any(a.enabled for a in D.alarms_at(s, hour, minute))
        ),
        *_HM,
        entity=_ALARM,
    ),
    spec(
        "alarm_label_is",
        "the alarm's label is label",
        lambda s, hour, minute, label: any(a.label == label for a in D.alarms_at(s, hour, minute)),
        *_HM,
        P("label"),
        entity=_ALARM,
    ),
    spec(
        "alarm_repeats_on",
        "the alarm repeats on exactly these weekdays (e.g. ['Mon', 'Wed'])",
        lambda s, hour, minute, days: any(a.days == _day_set(days) for a in D.alarms_at(s, hour, minute)),
        *_HM,
        P("days", "str_list"),
        entity=_ALARM,
    ),
    spec(
        "alarm_vibrate_is",
        "the alarm vibrates or not",
        lambda s, hour, minute, on: any(a.vibrate == on for a in D.alarms_at(s, hour, minute)),
        *_HM,
        P("on", "bool"),
        entity=_ALARM,
    ),
    spec(
        "alarm_sound_is",
        "the alarm rings with sound",
        lambda s, hour, minute, sound: any(a.sound == sound for a in D.alarms_at(s, hour, minute)),
        *_HM,
        C("sound", D.SOUNDS),
        entity=_ALARM,
    ),
    spec("alarm_count_is", "exactly n alarms exist", lambda s, n: len(s.alarms) == n, P("n", "int")),
    spec(
        "world_clock_exists",
        "a world clock shows city",
        lambda s, city: city in s.cities,
        C("city", _CITIES),
        entity=makes("world_clock", "city"),
    ),
    spec(
        "world_clock_absent",
        "no world clock shows city",
        lambda s, city: city not in s.cities,
        C("city", _CITIES),
        entity=uses("world_clock", "city"),
    ),
    spec("timer_running", "a timer is running", lambda s: s.timer_total > 0 and s.timer_since is not None),
    spec(
        "timer_duration_is",
        "the active timer was set to seconds",
        lambda s, seconds: s.timer_total == seconds,
        P("seconds", "int"),
    ),
    spec("stopwatch_running", "the stopwatch is running", lambda s: s.sw_since is not None),
    spec(
        "stopwatch_laps_at_least",
        "the stopwatch has recorded at least n laps",
        lambda s, n: len(s.laps) >= n,
        P("n", "int"),
    ),
    spec(
        "clock_style_is", "the clock style is style", lambda s, style: s.style == style, C("style", D.STYLES)
    ),
    spec(
        "home_time_zone_is",
        "the home time zone is city's",
        lambda s, city: s.home_city == city,
        C("city", D.HOME_ZONES),
    ),
    spec(
        "snooze_length_is",
        "alarms snooze for minutes",
        lambda s, minutes: s.snooze == minutes,
        C("minutes", D.SNOOZE_MINUTES),
    ),
    spec(
        "alarm_volume_is",
        "the alarm volume is level (0-10)",
        lambda s, level: s.alarm_volume == level,
        P("level", "int"),
    ),
    spec("use_24h_is", "times use the 24-hour format or not", lambda s, on: s.use_24h == on, P("on", "bool")),
)
