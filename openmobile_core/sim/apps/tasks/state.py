"""The Tasks app's state: typed tasks and lists, their filters, sorting and due-date labels."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import date

PRIORITIES = ["high", "medium", "low", "none"]
PRIORITY_LABELS = {"high": "High", "medium": "Medium", "low": "Low", "none": "None"}
SORTS = ["due", "priority", "title"]
SORT_LABELS = {"due": "By due date", "priority": "By priority", "title": "By title"}
FILTERS = ["my", "today", "upcoming", "completed"]
FILTER_LABELS = {"my": "My Tasks", "today": "Today", "upcoming": "Upcoming", "completed": "Completed"}
WEEKDAYS = ["Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun"]
MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]


@dataclass
class Task:
    id: int
    title: str
    list_name: str
    description: str = ""
    due: date | None = None
    priority: str = "none"
    done: bool = False


@dataclass
class TasksState:
    tasks: list[Task]
    lists: list[str]
    next_id: int
    filter: str = "my"  # one of FILTERS, or "list:<name>"
    sort: str = "due"
    show_completed: bool = False
    confirm_delete: bool = True
    default_priority: str = "none"
    default_list: str = "Inbox"


# queries ----------------------------------------------------------------------------------------
def find(s: TasksState, task_id: int | None) -> Task | None:
    return next((t for t in s.tasks if t.id == task_id), None)


def filter_label(s: TasksState) -> str:
    return s.filter[5:] if s.filter.startswith("list:") else FILTER_LABELS.get(s.filter, "My Tasks")


def matches(s: TasksState, t: Task, flt: str, today: date) -> bool:
    if flt == "completed":
        return t.done
    if flt == "today":
        return not t.done and t.due is not None and t.due <= today
    if flt == "upcoming":
        return not t.done and t.due is not None and t.due > today
    if flt.startswith("list:") and t.list_name != flt[5:]:
        return False
    return s.show_completed or not t.done


def sort_key(sort: str) -> Callable[[Task], tuple]:
    rank = {p: i for i, p in enumerate(PRIORITIES)}
    far = date(9999, 12, 31)
    if sort == "priority":
        return lambda t: (t.done, rank[t.priority], t.due or far, t.title.lower(), t.id)
    if sort == "title":
        return lambda t: (t.done, t.title.lower(), t.id)
    return lambda t: (t.done, t.due or far, rank[t.priority], t.title.lower(), t.id)


def visible(s: TasksState, today: date, flt: str | None = None) -> list[Task]:
    flt = flt or s.filter
    return sorted((t for t in s.tasks if matches(s, t, flt, today)), key=sort_key(s.sort))


def fmt_due(d: date, today: date) -> str:
    delta = (d - today).days
    if delta == 0:
        return "Today"
    if delta == 1:
        return "Tomorrow"
    if delta == -1:
        return "Yesterday"
    text = f"{WEEKDAYS[d.weekday()]}, {MONTHS[d.month - 1]} {d.day}"
    return text if d.year == today.year else f"{text}, {d.year}"


def subtitle(t: Task, today: date, *, show_list: bool = True) -> str:
    parts = []
    if t.done:
        parts.append("Completed")
    elif t.due is not None:
        parts.append(("Overdue: " if t.due < today else "Due ") + fmt_due(t.due, today))
    if show_list or not parts:
        parts.append(t.list_name)
    return " · ".join(parts)


def rename_list(s: TasksState, old: str, new: str) -> None:
    s.lists[s.lists.index(old)] = new
    for t in s.tasks:
        if t.list_name == old:
            t.list_name = new
    if s.filter == f"list:{old}":
        s.filter = f"list:{new}"
    if s.default_list == old:
        s.default_list = new


def delete_list(s: TasksState, name: str) -> None:
    """Remove a list and its tasks (as Tasks.org does); Inbox always stays."""
    if name == "Inbox" or name not in s.lists:
        return
    s.lists.remove(name)
    s.tasks = [t for t in s.tasks if t.list_name != name]
    if s.filter == f"list:{name}":
        s.filter = "my"
    if s.default_list == name:
        s.default_list = "Inbox"
