"""The Tasks app's checkers: pure predicates over ``TasksState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.apps.tasks.state import Task, TasksState


def _same(a: str, b: str) -> bool:
    return a.strip().lower() == b.strip().lower()


def _named(s: TasksState, title: str) -> list[Task]:
    return [t for t in s.tasks if _same(t.title, title)]


CHECKERS: dict[str, Callable[..., bool]] = {
    "task_exists": lambda s, title: bool(_named(s, title)),
    "task_absent": lambda s, title: not _named(s, title),
    "task_completed_is": lambda s, title, done: any(t.done == done for t in _named(s, title)),
    "task_due_is": lambda s, title, day: any(
        (t.due.isoformat() if t.due else None) == day for t in _named(s, title)
    ),
    "task_priority_is": lambda s, title, priority: any(t.priority == priority for t in _named(s, title)),
    "task_in_list": lambda s, title, name: any(_same(t.list_name, name) for t in _named(s, title)),
    "task_description_contains": lambda s, title, text: any(
        text.strip().lower() in t.description.lower() for t in _named(s, title)
    ),
    "list_exists": lambda s, name: any(_same(n, name) for n in s.lists),
    "list_absent": lambda s, name: not any(_same(n, name) for n in s.lists),
    "no_completed_tasks": lambda s: not any(t.done for t in s.tasks),
    "open_task_count_is": lambda s, n: sum(not t.done for t in s.tasks) == n,
    "sort_is": lambda s, order: s.sort == order,
}
