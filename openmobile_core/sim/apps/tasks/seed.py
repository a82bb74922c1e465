"""The Tasks app's seed data: tasks spread over the lists, some due soon, drawn from the rng."""

from __future__ import annotations

import random
from datetime import datetime, timedelta

from openmobile_core.sim.apps.tasks.state import Task, TasksState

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
