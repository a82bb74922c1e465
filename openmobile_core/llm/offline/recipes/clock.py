"""Offline task recipes for Clock: alarms, world clocks, timer, stopwatch and clock settings."""

from __future__ import annotations

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, hhmm, q, recipe
from openmobile_core.sim.apps.clock.state import CITIES, HOME_ZONES, SNOOZE_MINUTES, SOUNDS, STYLES

_LABELS = ["Gym", "Take medicine", "Team standup", "Water plants", "School run", "Piano practice"]
_DAY_SETS = [["Mon", "Tue", "Wed", "Thu", "Fri"], ["Sat", "Sun"], ["Mon", "Wed", "Fri"], ["Tue", "Thu"]]
_DAY_WORDS = {
    0: "every weekday",
    1: "on weekends",
    2: "on Mondays, Wednesdays and Fridays",
    3: "on Tuesdays and Thursdays",
}


def _free_time(c: RecipeCtx) -> tuple[int, int]:
    taken = {(a.hour, a.minute) for a in c.state.alarms}
    free = [(h, m) for h in range(5, 23) for m in (0, 15, 30, 45) if (h, m) not in taken]
    return c.pick(free)


@recipe("clock.new_alarm", "alarm", "add alarm", "repeat", "label")
def new_alarm(c: RecipeCtx) -> Draft | None:
    h, m = _free_time(c)
    label = c.pick(_LABELS)
    i = c.rng.randrange(len(_DAY_SETS))
    days = _DAY_SETS[i]
    return Draft(
        f"Set an alarm for {hhmm(h, m)} labelled {q(label)} that repeats {_DAY_WORDS[i]}.",
        "New alarms take a time, a label and repeat days.",
        (("alarm_exists", (h, m)), ("alarm_label_is", (h, m, label)), ("alarm_repeats_on", (h, m, days))),
    )


@recipe("clock.delete_alarm", "alarm", "delete")
def delete_alarm(c: RecipeCtx) -> Draft | None:
    if not c.state.alarms:
        return None
    a = c.pick(c.state.alarms)
    return Draft(
        f"I no longer need the {hhmm(a.hour, a.minute)} alarm; delete it and leave the other alarms untouched.",
        f"The alarm list shows an alarm at {hhmm(a.hour, a.minute)}.",
        (("alarm_absent", (a.hour, a.minute)), ("alarm_count_is", (len(c.state.alarms) - 1,))),
    )


@recipe("clock.silence_alarm", "alarm", "switch", "vibrate", "enabled")
def silence_alarm(c: RecipeCtx) -> Draft | None:
    def alone(a) -> bool:  # the checker reads every alarm at that time
        return sum((b.hour, b.minute) == (a.hour, a.minute) for b in c.state.alarms) == 1

    a = c.maybe_pick([a for a in c.state.alarms if a.enabled and alone(a)])
    if a is None:
        return None
    checks = [("alarm_disabled", (a.hour, a.minute))]
    if a.vibrate:
        checks.append(("alarm_vibrate_is", (a.hour, a.minute, False)))
    return Draft(
        f"Switch off the {hhmm(a.hour, a.minute)} alarm without deleting it, and make sure it will not vibrate.",
        "Alarms can be toggled and have a vibrate option.",
        tuple(checks),
    )


@recipe("clock.alarm_sound", "alarm", "sound", "ringtone")
def alarm_sound(c: RecipeCtx) -> Draft | None:
    if not c.state.alarms:
        return None
    a = c.pick(c.state.alarms)
    sound = c.pick([s for s in SOUNDS if s not in ("Silent", a.sound)])
    return Draft(
        f"Change the ringtone of my {hhmm(a.hour, a.minute)} alarm to {q(sound)}.",
        "Each alarm has its own sound.",
        (("alarm_sound_is", (a.hour, a.minute, sound)),),
    )


@recipe("clock.add_cities", "world clock", "city", "time zone", "clock")
def add_cities(c: RecipeCtx) -> Draft | None:
    free = [name for name, _, _ in CITIES if name not in c.state.cities]
    a, b = c.sample(free, 2)
    return Draft(
        f"Add world clocks for {q(a)} and {q(b)} so I can see both local times.",
        "The Clock tab lists world clocks by city.",
        (("world_clock_exists", (a,)), ("world_clock_exists", (b,))),
    )


@recipe("clock.remove_city", "world clock", "city", "remove")
def remove_city(c: RecipeCtx) -> Draft | None:
    if not c.state.cities:
        return None
    city = c.pick(c.state.cities)
    return Draft(
        f"Remove the {q(city)} world clock from the Clock tab.",
        f"{city} is one of the world clocks shown.",
        (("world_clock_absent", (city,)),),
    )


@recipe("clock.timer", "timer", "countdown", "start")
def timer(c: RecipeCtx) -> Draft | None:
    minutes, seconds = c.pick([(12, 30), (7, 45), (25, 0), (3, 15), (18, 0)])
    spoken = f"{minutes} minutes" + (f" {seconds} seconds" if seconds else "")
    return Draft(
        f"Start a {spoken} timer for my tea in the Clock app.",
        "The Timer tab takes hours, minutes and seconds.",
        (("timer_running", ()), ("timer_duration_is", (minutes * 60 + seconds,))),
    )


@recipe("clock.stopwatch", "stopwatch", "lap")
def stopwatch(c: RecipeCtx) -> Draft | None:
    n = c.pick([2, 3, 4])
    return Draft(
        f"Run the stopwatch and record {n} laps while it keeps running.",
        "The Stopwatch tab has start and lap buttons.",
        (("stopwatch_running", ()), ("stopwatch_laps_at_least", (n,))),
    )


@recipe("clock.preferences", "settings", "style", "snooze", "24-hour", "home time zone")
def preferences(c: RecipeCtx) -> Draft | None:
    style = c.pick([s for s in STYLES if s != c.state.style])
    snooze = c.pick([m for m in SNOOZE_MINUTES if m != c.state.snooze])
    return Draft(
        f"In the Clock settings, switch the clock style to {q(style)} and set the snooze length to {snooze} minutes.",
        "Clock settings hold the style and the snooze length.",
        (("clock_style_is", (style,)), ("snooze_length_is", (snooze,))),
    )


@recipe("clock.home_zone", "home time zone", "time zone", "settings", "24-hour")
def home_zone(c: RecipeCtx) -> Draft | None:
    city = c.pick([z for z in HOME_ZONES if z != c.state.home_city])
    return Draft(
        f"Set my home time zone to {q(city)} and switch the clock to the 24-hour format.",
        "Both are Clock settings.",
        (("home_time_zone_is", (city,)), ("use_24h_is", (not c.state.use_24h,))),
    )


@recipe("clock.ask_enabled", "alarm", "enabled", "switch")
def ask_enabled(c: RecipeCtx) -> Draft | None:
    n = sum(a.enabled for a in c.state.alarms)
    return Draft(
        "In the Clock app's 'Alarm' tab, how many alarms are currently switched on? Answer with a single number.",
        "The alarm list shows a switch per alarm.",
        (),
        str(n),
    )


@recipe("clock.ask_earliest", "alarm", "time", "repeat")
def ask_earliest(c: RecipeCtx) -> Draft | None:
    on = sorted((a.hour, a.minute) for a in c.state.alarms if a.enabled)
    if not on:
        return None
    return Draft(
        "What is the earliest time of day that an enabled alarm is set for? Answer with the time only, like 6:30 AM.",
        "Enabled alarms are listed with their times.",
        (),
        hhmm(*on[0]),
    )


RECIPES = (
    new_alarm,
    delete_alarm,
    silence_alarm,
    alarm_sound,
    add_cities,
    remove_city,
    timer,
    stopwatch,
    preferences,
    home_zone,
    ask_enabled,
    ask_earliest,
)
