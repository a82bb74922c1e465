"""The Tasks app's checker vocabulary: pure predicates over ``TasksState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from openmobile_core.sim.apps.tasks.state import PRIORITIES, SORTS, Task, TasksState
from openmobile_core.sim.vocab import C, EntityKind, P, makes, same, spec, uses


def _named(s: TasksState, title: str) -> list[Task]:
    return [t for t in s.tasks if same(t.title, title)]


ENTITIES = (
    EntityKind("task", "tasks (title)", lambda s: [(t.title,) for t in s.tasks]),
    EntityKind("list", "task lists (name)", lambda s: [(n,) for n in s.lists]),
)

_TASK = uses("task", "title")

CHECKERS = (
    spec(
        "task_exists",
        "a task titled title exists",
        lambda s, title: bool(_named(s, title)),
        P("title"),
        entity=makes("task", "title"),
    ),
    spec(
        "task_absent",
        "no task is titled title",
        lambda s, title: not _named(s, title),
        P("title"),
        entity=_TASK,
    ),
    spec(
        "task_completed_is",
        "the task is completed (True) or open (False)",
        lambda s, title, done: any(t.done == done for t in _named(s, title)),
        P("title"),
        P("done", "bool"),
        entity=_TASK,
    ),
    spec(
        "task_due_is",
        "the task is due on day",
        lambda s, title, day: any((t.due.isoformat() if t.due else None) == day for t in _named(s, title)),
        P("title"),
        P("day", "date"),
        entity=_TASK,
    ),
    spec(
        "task_priority_is",
        "the task has priority",
        lambda s, title, priority: any(t.priority == priority for t in _named(s, title)),
        P("title"),
        C("priority", PRIORITIES),
        entity=_TASK,
    ),
    spec(
        "task_in_list",
        "the task is in the list name",
        lambda s, title, name: any(same(t.list_name, name) for t in _named(s, title)),
        P("title"),
        P("name"),
        entity=_TASK,
    ),
    spec(
        "task_description_contains",
        "the task's description contains text",
        lambda s, title, text: any(text.strip().lower() in t.description.lower() for t in _named(s, title)),
        P("title"),
        P("text"),
        entity=_TASK,
    ),
    spec(
        "list_exists",
        "a list named name exists",
        lambda s, name: any(same(n, name) for n in s.lists),
        P("name"),
        entity=makes("list", "name"),
    ),
    spec(
        "list_absent",
        "no list is named name",
        lambda s, name: not any(same(n, name) for n in s.lists),
        P("name"),
        entity=uses("list", "name"),
    ),
    spec("no_completed_tasks", "no task is completed", lambda s: not any(t.done for t in s.tasks)),
    spec(
        "open_task_count_is",
        "exactly n tasks are open",
        lambda s, n: sum(not t.done for t in s.tasks) == n,
        P("n", "int"),
    ),
    spec("sort_is", "tasks are sorted by order", lambda s, order: s.sort == order, C("order", SORTS)),
)
