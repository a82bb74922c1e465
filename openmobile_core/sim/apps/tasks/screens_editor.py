"""Tasks' task editor and its due-date picker.

The editor keeps its non-text values (due date, priority, list, completed) in its own stack entry's
args; the picker and the choice dialogs stacked above it write into that entry, so nothing is saved
until the user taps Save.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import date, timedelta
from typing import Any

import openmobile_core.sim.apps.tasks.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.tasks.state import Task, TasksState
from openmobile_core.sim.apps.tasks.widgets import new_args
from openmobile_core.sim.patterns import date_args_from_today, date_wheels

FULL_MONTHS = T.MONTH_NAMES
FULL_WEEKDAYS = T.WEEKDAY_NAMES


def edit(app: App) -> None:
    """The task editor; nothing is saved until Save."""

    @app.screen("edit")
    def build(c: Ctx) -> None:
        s: TasksState = c.state
        a = c.entry.args
        for key, value in new_args(c).items():
            a.setdefault(key, value)
        task = D.find(s, a.get("id"))

        def save() -> None:
            title = c.form("title").strip()
            if not title:
                return
            target = task
            if target is None:
                target = Task(s.next_id, title, a["list"])
                s.next_id += 1
                s.tasks.append(target)
            target.title = title
            target.description = c.form("description").strip()
            target.due = date.fromisoformat(a["due"]) if a["due"] else None
            target.priority, target.done = a["priority"], a["done"]
            target.list_name = a["list"] if a["list"] in s.lists else "Inbox"
            c.pop()

        def delete() -> None:
            if s.confirm_delete:
                c.push("delete", id=task.id)
            else:
                s.tasks.remove(task)
                c.pop()

        actions: tuple = (("check", "Save", save, c.f("save")),)
        if task is not None:
            actions = (("delete", "Delete task", delete, c.f("delete")), *actions)
        c.ui.app_bar("New task" if task is None else "Edit task", back=c.back(), actions=actions)
        _fields(c, task, a, save)


def _fields(c: Ctx, task: Task | None, a: dict[str, Any], save: Callable[[], None]) -> None:
    """The task editor's fields and its due date, priority, list and completed rows (from ``a``)."""
    today = c.now().date()
    due = date.fromisoformat(a["due"]) if a["due"] else None
    y, m, d = (due or today).year, (due or today).month, (due or today).day
    with c.ui.scroll("editor"):
        c.ui.field(
            "title", "Task title", value=task.title if task else "", func=c.f("title"), rid="task_title"
        )
        c.ui.field(
            "description",
            "Description",
            value=task.description if task else "",
            multiline=True,
            lines=2,
            func=c.f("description"),
            rid="task_description",
        )
        c.ui.spacer(16)
        c.ui.row(
            "Due date",
            D.fmt_due(due, today) if due else "No due date",
            on_click=c.go("due_picker", y=y, m=m, d=d),
            func=c.f("due"),
            rid="due_row",
        )
        c.ui.row(
            "Priority",
            D.PRIORITY_LABELS[a["priority"]],
            on_click=c.go("priority", target="task"),
            func=c.f("priority"),
            rid="priority_row",
        )
        c.ui.row(
            "List",
            a["list"],
            on_click=c.go("list_choice", target="task"),
            func=c.f("list"),
            rid="list_row",
        )
        c.ui.switch_row(
            "Completed",
            a["done"],
            lambda: a.__setitem__("done", not a["done"]),
            func=c.f("done"),
            rid="done_row",
        )
        c.ui.button("Save", save, func=c.f("save"))


def due_picker(app: App) -> None:
    """The due-date picker: quick dates and date wheels."""

    @app.screen("due_picker")
    def build(c: Ctx) -> None:
        a = c.entry.args
        today = c.now().date()
        date_args_from_today(c)
        y, m = a["y"], a["m"]
        dim = (date(y + (m == 12), m % 12 + 1, 1) - date(y, m, 1)).days
        dd = min(a["d"], dim)
        years = list(range(2024, 2036))
        quick = [today, today + timedelta(days=1), today + timedelta(days=7)]

        def jump(i: int) -> Callable[[], None]:
            return lambda: a.update(y=quick[i].year, m=quick[i].month, d=quick[i].day)

        def commit(value: str | None) -> Callable[[], None]:
            def handler() -> None:
                c.set_below("due", value)
                c.pop()

            return handler

        picked = date(y, m, dd)
        c.ui.app_bar("Due date", back=c.back())
        c.ui.text(
            f"{FULL_WEEKDAYS[picked.weekday()]}, {FULL_MONTHS[m - 1]} {dd}, {y}",
            size=T.TITLE - 4,
            bold=True,
            h=160,
            align="center",
        )
        c.ui.chips(
            ["Today", "Tomorrow", "Next week"],
            quick.index(picked) if picked in quick else None,
            jump,
            func=c.f("quick"),
        )
        c.ui.spacer(30)
        date_wheels(
            c,
            day=dd,
            month=m,
            year=y,
            days=dim,
            months=[n[:3] for n in FULL_MONTHS],
            years=years,
            change=a.__setitem__,
        )
        c.ui.spacer(40)
        c.ui.buttons(
            [
                ("OK", commit(picked.isoformat()), c.f("ok")),
                ("Clear", commit(None), c.f("clear")),
                ("Cancel", c.back(), c.f("cancel")),
            ]
        )
