"""Data of the simulated Tasks app: typed tasks and lists, seeding, filters, sorting and checkers."""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from datetime import date, datetime, timedelta

PRIORITIES = ["high", "medium", "low", "none"]
PRIORITY_LABELS = {"high": "High", "medium": "Medium", "low": "Low", "none": "None"}
SORTS = ["due", "priority", "title"]
SORT_LABELS = {"due": "By due date", "priority": "By priority", "title": "By title"}
FILTERS = ["my", "today", "upcoming", "completed"]
FILTER_LABELS = {"my": "My Tasks", "today": "Today", "upcoming": "Upcoming", "completed": "Completed"}
WEEKDAYS = ["Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun"]
MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]

SEED_TASKS = {
    "Work": [
        "Prepare quarterly report",
        "Email Dana about the contract",
        "Update project roadmap",
        "Review pull request #482",
        "Book meeting room for Friday",
        "Submit expense report",
        "Schedule 1:1 with new hire",
        "Fix login bug on staging",
        "Draft release blog post",
        "Renew SSL certificate",
    ],
    "Personal": [
        "Call mom",
        "Renew passport",
        "Pay electricity bill",
        "Book dentist appointment",
        "Return library books",
        "Plan weekend hike",
        "Water the plants",
        "Cancel gym trial",
        "Pick up dry cleaning",
        "Buy birthday gift for Alex",
        "Change car oil",
        "Back up phone photos",
    ],
    "Shopping": [
        "Buy milk",
        "Buy eggs and bread",
        "Order printer ink",
        "Get AA batteries",
        "Buy coffee beans",
        "Pick up prescription",
        "Buy dog food",
        "Buy light bulbs",
    ],
    "Inbox": [
        "Read Atomic Habits",
        "Look into solar panels",
        "Try the new ramen place",
        "Sort out old clothes",
        "Learn basic Spanish phrases",
        "Fix the squeaky door",
    ],
}
NOTES = [
    "Check the shared drive for the latest numbers.",
    "Ask Sam if he can help.",
    "Before the end of the week.",
    "The receipt is in the kitchen drawer.",
    "Use the coupon from the newsletter.",
    "Needs the reference number from the last email.",
    "Low effort, do it on the way home.",
    "Compare prices online first.",
]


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


def seed_state(rng: random.Random, now: datetime) -> TasksState:
    today = now.date()
    pool = [(name, title) for name, titles in SEED_TASKS.items() for title in titles]
    picked = rng.sample(pool, rng.randint(24, 32))
    tasks = []
    for i, (list_name, title) in enumerate(picked):
        due = today + timedelta(days=rng.randint(-4, 21)) if rng.random() < 0.6 else None
        if i < 3:
            due = today
        tasks.append(
            Task(
                id=i + 1,
                title=title,
                list_name=list_name,
                description=rng.choice(NOTES) if rng.random() < 0.35 else "",
                due=due,
                priority=rng.choice(["high", "medium", "medium", "low", "none", "none", "none"]),
                done=i >= 3 and rng.random() < 0.2,
            )
        )
    return TasksState(
        tasks=tasks,
        lists=["Inbox", "Work", "Personal", "Shopping"],
        next_id=len(tasks) + 1,
        sort=rng.choice(["due", "due", "priority"]),
        show_completed=rng.random() < 0.3,
    )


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


# checkers ---------------------------------------------------------------------------------------
def _same(a: str, b: str) -> bool:
    return a.strip().lower() == b.strip().lower()


def _named(s: TasksState, title: str) -> list[Task]:
    return [t for t in s.tasks if _same(t.title, title)]


def checkers() -> dict[str, Callable[..., bool]]:
    return {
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
