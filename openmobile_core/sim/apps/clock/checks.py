"""Clock's checkers: pure predicates over ``ClockState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.clock.state as D


def _day_set(names: list[str]) -> list[int]:
    return sorted(D.DAYS.index(n[:3].title()) for n in names if n[:3].title() in D.DAYS)


CHECKERS: dict[str, Callable[..., bool]] = {
    "alarm_exists": lambda s, hour, minute: bool(D.alarms_at(s, hour, minute)),
    "alarm_absent": lambda s, hour, minute: not D.alarms_at(s, hour, minute),
    "alarm_enabled": lambda s, hour, minute: any(a.enabled for a in D.alarms_at(s, hour, minute)),
    "alarm_disabled": lambda s, hour, minute: (
        bool(D.alarms_at(s, hour, minute)) and not any(a.enabled for a in D.alarms_at(s, hour, minute))
    ),
    "alarm_label_is": lambda s, hour, minute, label: any(
        a.label == label for a in D.alarms_at(s, hour, minute)
    ),
    "alarm_repeats_on": lambda s, hour, minute, days: any(
        a.days == _day_set(days) for a in D.alarms_at(s, hour, minute)
    ),
    "alarm_vibrate_is": lambda s, hour, minute, on: any(
        a.vibrate == on for a in D.alarms_at(s, hour, minute)
    ),
    "alarm_sound_is": lambda s, hour, minute, sound: any(
        a.sound == sound for a in D.alarms_at(s, hour, minute)
    ),
    "alarm_count_is": lambda s, n: len(s.alarms) == n,
    "world_clock_exists": lambda s, city: city in s.cities,
    "world_clock_absent": lambda s, city: city not in s.cities,
    "timer_running": lambda s: s.timer_total > 0 and s.timer_since is not None,
    "timer_duration_is": lambda s, seconds: s.timer_total == seconds,
    "stopwatch_running": lambda s: s.sw_since is not None,
    "stopwatch_laps_at_least": lambda s, n: len(s.laps) >= n,
    "clock_style_is": lambda s, style: s.style == style,
    "home_time_zone_is": lambda s, city: s.home_city == city,
    "snooze_length_is": lambda s, minutes: s.snooze == minutes,
    "alarm_volume_is": lambda s, level: s.alarm_volume == level,
    "use_24h_is": lambda s, on: s.use_24h == on,
}
