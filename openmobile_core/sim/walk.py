"""A seeded random walk straight on a ``Phone`` (no screenshots): the simulator's own soak test."""

from __future__ import annotations

import random
from collections import Counter

from openmobile_core.sim.phone import Phone
from openmobile_core.ui.hierarchy import parse_hierarchy


def random_walk(
    phone: Phone, package: str, steps: int, rng: random.Random, *, stay_in_app: bool = True
) -> Counter[str]:
    """Act ``steps`` times on random interactable elements (plus scrolls, back, text); return the
    state ids seen and how often. Relaunches ``package`` when the walk leaves it."""
    phone.launch(package)
    seen: Counter[str] = Counter()
    words = ["Alice", "meeting", "42", "2026-10-20", "groceries", "hello world", "x"]
    for _ in range(steps):
        frame = phone.frame()
        seen[frame.state_id] += 1
        if stay_in_app and frame.package != package and frame.package != "android":
            phone.launch(package)
            continue
        elements = [e for e in parse_hierarchy(phone.hierarchy()) if e.is_interactable]
        roll = rng.random()
        if roll < 0.08:
            phone.press_key("back")
        elif roll < 0.16:
            phone.swipe(540, 1800, 540, 700) if rng.random() < 0.5 else phone.swipe(540, 700, 540, 1800)
        elif roll < 0.22 and phone.focused_text() is not None:
            phone.type_text(rng.choice(words))
        elif roll < 0.25 and phone.focused_text() is not None:
            phone.press_key("enter")
        elif elements:
            element = rng.choice(elements)
            x, y = element.bounds.center
            if element.long_clickable and rng.random() < 0.1:
                phone.long_press(x, y)
            else:
                phone.tap(x, y)
        else:
            phone.press_key("back")
    seen[phone.frame().state_id] += 1
    return seen
