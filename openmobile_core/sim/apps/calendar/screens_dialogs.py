"""The Calendar's choice dialogs (repeat, reminder, duration, week start), which write into the
editor below or into the settings, and the delete-event confirmation."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import openmobile_core.sim.apps.calendar.state as D
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.patterns import choice_dialog, delete_record_dialog


def _arg_of(key: str) -> Callable[[Ctx], Any]:
    """Read the editor's ``key`` arg (the editor is the entry under a choice dialog)."""

    def get(c: Ctx) -> Any:
        below = c.entry_below()
        return below.args.get(key) if below is not None else None

    return get


def _put_arg(key: str) -> Callable[[Ctx, Any], None]:
    return lambda c, value: c.set_below(key, value)


def _reminder_get(c: Ctx) -> Any:
    return c.state.default_reminder if c.arg("target") == "default" else _arg_of("reminder")(c)


def _reminder_put(c: Ctx, value: Any) -> None:
    if c.arg("target") == "default":
        c.state.default_reminder = value
    else:
        _put_arg("reminder")(c, value)


def repeat(app: App) -> None:
    """The editor's repeat-rule choice."""
    choice_dialog(
        app,
        "repeat",
        options=[(D.REPEAT_LABELS[r], r) for r in D.REPEATS],
        current=_arg_of("repeat"),
        choose=_put_arg("repeat"),
    )


def reminder(app: App) -> None:
    """The reminder choice, for the event being edited or as the default."""
    choice_dialog(
        app,
        "reminder",
        options=[(D.REMINDER_LABELS[r], r) for r in D.REMINDERS],
        current=_reminder_get,
        choose=_reminder_put,
    )


def duration(app: App) -> None:
    """The editor's duration choice."""
    choice_dialog(
        app,
        "duration",
        options=[(D.fmt_duration(v), v) for v in D.DURATIONS],
        current=_arg_of("duration"),
        choose=_put_arg("duration"),
    )


def week_start(app: App) -> None:
    """The week-start choice."""
    choice_dialog(app, "week_start", options=D.WEEK_STARTS, attr="week_start")


def delete(app: App) -> None:
    """The confirmation before deleting an event."""
    delete_record_dialog(
        app,
        "delete",
        noun="event",
        find=lambda c: D.find(c.state, c.arg("id")),
        records=lambda c: c.state.events,
    )
