"""Offline task recipes for the Tasks app: creating, completing, rescheduling, lists, sorting, lookups."""

from __future__ import annotations

from datetime import timedelta

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, joined, nice_day, q, recipe
from openmobile_core.sim.apps.tasks.state import PRIORITY_LABELS, SORT_LABELS, SORTS

_NEW_TASKS = [
    "Book flights for the reunion",
    "Order printer ink",
    "Submit expense report",
    "Call the landlord",
    "Return library books",
    "Plan Saturday hike",
]
_NEW_LISTS = ["Errands", "Home repairs", "Trip prep", "Side project"]
_NOTES = ["Check the receipt folder first", "Needs approval from Dana", "Use the blue folder", "Before noon"]


def _unique(c: RecipeCtx, *, done: bool | None = None) -> list[str]:
    count: dict[str, int] = {}
    for t in c.state.tasks:
        count[t.title.lower()] = count.get(t.title.lower(), 0) + 1
    return [
        t.title for t in c.state.tasks if count[t.title.lower()] == 1 and (done is None or t.done == done)
    ]


@recipe("tasks.create", "new task", "add", "create", "due", "priority")
def create(c: RecipeCtx) -> Draft | None:
    title = c.fresh(_NEW_TASKS, [t.title for t in c.state.tasks])
    if title is None:
        return None
    day = c.today + timedelta(days=c.rng.randrange(1, 10))
    priority = c.pick(["high", "medium", "low"])
    lst = c.pick(c.state.lists)
    return Draft(
        f"Add a task {q(title)} to my {q(lst)} list, due {nice_day(day)} with {PRIORITY_LABELS[priority].lower()} "
        "priority.",
        "The task editor sets the title, list, due date and priority.",
        (
            ("task_exists", (title,)),
            ("task_in_list", (title, lst)),
            ("task_due_is", (title, day.isoformat())),
            ("task_priority_is", (title, priority)),
        ),
    )


@recipe("tasks.complete", "complete", "done", "check", "task")
def complete(c: RecipeCtx) -> Draft | None:
    open_ = _unique(c, done=False)
    if len(open_) < 2:
        return None
    a, b = c.sample(open_, 2)
    return Draft(
        f"I finished {q(a)} and {q(b)}; mark both tasks as completed.",
        "Open tasks have a checkbox.",
        (("task_completed_is", (a, True)), ("task_completed_is", (b, True))),
    )


@recipe("tasks.delete", "delete", "remove", "task")
def delete(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_unique(c))
    if title is None:
        return None
    return Draft(
        f"Delete the task {q(title)} entirely; I won't be doing it.",
        f"{title} is in the task list.",
        (("task_absent", (title,)),),
    )


@recipe("tasks.new_list", "list", "new list", "move", "lists")
def new_list(c: RecipeCtx) -> Draft | None:
    name = c.fresh(_NEW_LISTS, c.state.lists)
    titles = _unique(c, done=False)
    if name is None or not titles:
        return None
    title = c.pick(titles)
    return Draft(
        f"Create a new list called {q(name)} and move {q(title)} into it.",
        "Lists are created from the drawer; a task's list is set in its editor.",
        (("list_exists", (name,)), ("task_in_list", (title, name))),
    )


@recipe("tasks.reschedule", "due", "date", "priority", "edit")
def reschedule(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_unique(c, done=False))
    if title is None:
        return None
    t = next(x for x in c.state.tasks if x.title == title)
    day = c.today + timedelta(days=c.rng.randrange(2, 12))
    priority = c.pick([p for p in ("high", "medium", "low") if p != t.priority])
    return Draft(
        f"Push {q(title)} back to {nice_day(day)} and change its priority to {PRIORITY_LABELS[priority].lower()}.",
        "The editor changes due dates and priorities.",
        (("task_due_is", (title, day.isoformat())), ("task_priority_is", (title, priority))),
    )


@recipe("tasks.delete_list", "list", "delete list", "lists")
def delete_list(c: RecipeCtx) -> Draft | None:
    name = c.maybe_pick([n for n in c.state.lists if n != "Inbox"])
    if name is None:
        return None
    return Draft(
        f"Remove the {q(name)} list together with its tasks.",
        "Lists other than Inbox can be deleted.",
        (("list_absent", (name,)),),
    )


@recipe("tasks.describe", "description", "note", "details")
def describe(c: RecipeCtx) -> Draft | None:
    title = c.maybe_pick(_unique(c, done=False))
    if title is None:
        return None
    note = c.pick(_NOTES)
    return Draft(
        f"Add {q(note)} to the description of {q(title)}.",
        "Tasks keep a free-text description.",
        (("task_description_contains", (title, note)),),
    )


@recipe("tasks.sort", "sort", "order", "settings")
def sort(c: RecipeCtx) -> Draft | None:
    order = c.pick([s for s in SORTS if s != c.state.sort])
    return Draft(
        f"Change how my tasks are ordered to {q(SORT_LABELS[order])}.",
        "The sort menu orders the task list.",
        (("sort_is", (order,)),),
    )


@recipe("tasks.ask_list", "list", "open", "count", "tasks")
def ask_list(c: RecipeCtx) -> Draft | None:
    name = c.pick(c.state.lists)
    n = sum(not t.done and t.list_name == name for t in c.state.tasks)
    return Draft(
        f"How many unfinished tasks are in my {q(name)} list? Answer with a single number.",
        "Each list shows its open tasks.",
        (),
        str(n),
    )


@recipe("tasks.ask_overdue", "due", "today", "overdue", "upcoming")
def ask_overdue(c: RecipeCtx) -> Draft | None:
    due = sorted(t.title for t in c.state.tasks if not t.done and t.due is not None and t.due <= c.today)
    return Draft(
        "Which open tasks are due today or overdue? Answer with their titles only, separated by commas, "
        "or 'none'.",
        "The Today filter lists tasks due today and overdue ones.",
        (),
        joined(due) or "none",
    )


RECIPES = (create, complete, delete, new_list, reschedule, delete_list, describe, sort, ask_list, ask_overdue)
