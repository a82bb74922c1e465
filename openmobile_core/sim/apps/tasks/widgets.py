"""View helpers of the Tasks screens: the task row with its checkbox and the editor's arguments."""

from __future__ import annotations

from typing import Any

import openmobile_core.sim.apps.tasks.state as D
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.tasks.state import Task, TasksState

PRIORITY_META = {"high": "High", "medium": "Medium", "low": "Low", "none": ""}
PRIORITY_COLORS = {"high": (229, 57, 53), "medium": (245, 124, 0), "low": (30, 136, 229)}


def edit_args(t: Task) -> dict[str, Any]:
    due = t.due.isoformat() if t.due else None
    return dict(id=t.id, due=due, priority=t.priority, list=t.list_name, done=t.done)


def new_args(c: Ctx) -> dict[str, Any]:
    s: TasksState = c.state
    name = s.filter[5:] if s.filter.startswith("list:") else s.default_list
    due = c.now().date().isoformat() if s.filter == "today" else None
    return dict(id=None, due=due, priority=s.default_priority, list=name, done=False)


def task_row(c: Ctx, t: Task, row_func: str, check_func: str) -> None:
    def toggle() -> None:
        t.done = not t.done

    in_list = c.screen.id == "main" and c.state.filter.startswith("list:")
    row = c.ui.row(
        t.title,
        D.subtitle(t, c.now().date(), show_list=not in_list),
        on_click=c.go("edit", **edit_args(t)),
        func=c.f(row_func),
        rid="task_row",
        trailing="checkbox",
        checked=t.done,
        on_toggle=toggle,
        trailing_func=c.f(check_func),
        meta=PRIORITY_META[t.priority],
        desc=f"{t.title}, priority {D.PRIORITY_LABELS[t.priority].lower()}",
    )
    for child in row.children:  # the priority label is coloured like Tasks.org's checkboxes
        if child.rid.endswith(":id/meta"):
            child.style.update(color=PRIORITY_COLORS[t.priority], bold=True)
