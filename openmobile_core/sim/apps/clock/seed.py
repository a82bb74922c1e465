"""Clock's initial data drawn from the seed: alarms, the phone's time zone, world clocks, preferences."""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.apps.clock.state import CITIES, SOUNDS, Alarm, ClockState

LABELS = [
    "Wake up",
    "Gym",
    "Take medicine",
    "Pick up kids",
    "Team standup",
    "Walk the dog",
    "Water plants",
    "Lunch",
    "Bedtime",
    "Call mom",
    "Yoga",
    "Leave for work",
    "Trash day",
    "Piano practice",
]


def seed_state(rng: random.Random, now: datetime) -> ClockState:
    slots = [(h, m) for h in range(5, 23) for m in range(0, 60, 5)]
    times = sorted(rng.sample(slots, rng.randint(14, 18)))
    patterns = [[0, 1, 2, 3, 4], [5, 6], list(range(7)), [], []]
    alarms = []
    for i, (h, m) in enumerate(times):
        days = rng.choice(patterns) if rng.random() < 0.8 else sorted(rng.sample(range(7), rng.randint(1, 4)))
        alarms.append(
            Alarm(
                id=i + 1,
                hour=h,
                minute=m,
                days=list(days),
                label=rng.choice(LABELS) if rng.random() < 0.6 else "",
                enabled=rng.random() < 0.55,
                vibrate=rng.random() < 0.7,
                sound=rng.choice(SOUNDS[1:]),
            )
        )
    device = rng.choice(["New York", "Chicago", "Los Angeles", "London", "Paris"])
    others = [c[0] for c in CITIES if c[0] != device]
    return ClockState(
        alarms=alarms,
        cities=rng.sample(others, rng.randint(4, 6)),
        device_city=device,
        home_city=device,
        next_id=len(alarms) + 1,
        style=rng.choice(["Digital", "Digital", "Analog"]),
        use_24h=rng.random() < 0.25,
        snooze=rng.choice([5, 10, 10, 15]),
        alarm_volume=rng.randint(4, 9),
        timer_m=rng.choice([1, 3, 5, 10, 15]),
    )
