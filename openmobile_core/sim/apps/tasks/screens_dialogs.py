"""Tasks' choice dialogs (priority, list, sort), which write into the editor below or into the
settings, and the delete-task confirmation."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import openmobile_core.sim.apps.tasks.state as D
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.patterns import choice_dialog, delete_record_dialog
from openmobile_core.sim.views import Entry


def _choice(
    app: App,
    screen: str,
    options: Callable[[Ctx], list[tuple[str, Any]]],
    key: str,
    default_attr: str,
) -> None:
    """A single-choice dialog writing the editor's ``key`` arg, or ``default_attr`` of the state
    when opened from settings (``target="default"``) or when ``key`` is empty."""

    def editor(c: Ctx) -> Entry | None:
        below = c.entry_below()
        return None if c.arg("target") != "task" else below

    def current(c: Ctx) -> Any:
        below = editor(c)
        return getattr(c.state, default_attr) if below is None else below.args.get(key)

    def choose(c: Ctx, value: Any) -> None:
        below = editor(c)
        if below is None:
            setattr(c.state, default_attr, value)
        else:
            below.args[key] = value

    choice_dialog(app, screen, options=options, current=current, choose=choose)


def priority(app: App) -> None:
    """The priority choice, for the task being edited or as the default."""
    _choice(
        app,
        "priority",
        lambda c: [(D.PRIORITY_LABELS[p], p) for p in D.PRIORITIES],
        "priority",
        "default_priority",
    )


def list_choice(app: App) -> None:
    """The task-list choice, for the task being edited or as the default."""
    _choice(
        app,
        "list_choice",
        lambda c: [(n, n) for n in c.state.lists],
        "list",
        "default_list",
    )


def sort(app: App) -> None:
    """The sort-order choice."""
    _choice(
        app,
        "sort",
        lambda c: [(D.SORT_LABELS[k], k) for k in D.SORTS],
        "",
        "sort",
    )


def delete(app: App) -> None:
    """The confirmation before deleting a task."""
    delete_record_dialog(
        app,
        "delete",
        noun="task",
        find=lambda c: D.find(c.state, c.arg("id")),
        records=lambda c: c.state.tasks,
    )
