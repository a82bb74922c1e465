"""What an offline task recipe is: an intent with the context words it fits, composing a concrete
instruction and its goal from the app's data on the task's initial phone."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import date
from typing import Any, TypeVar

from openmobile_core.store.records.tasks import Goal, GoalCheck

T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class Draft:
    """A composed task: instruction, reasoning, checks as (name, args), and a question's answer."""

    task: str
    reasoning: str
    checks: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    answer: str | None = None


@dataclass(frozen=True, slots=True)
class RecipeCtx:
    """What a recipe composes from: the app's state on the task's initial phone, its label, the phone's
    today, and the seeded randomness of this synthesis call."""

    app: str
    label: str
    state: Any
    today: date
    rng: random.Random

    def pick(self, items: Sequence[T]) -> T:
        return items[self.rng.randrange(len(items))]

    def maybe_pick(self, items: Sequence[T]) -> T | None:
        """A random item of ``items``, or None (drawing nothing) when there is none: a recipe whose
        intent needs an entity returns None then."""
        return self.pick(items) if items else None

    def sample(self, items: Sequence[T], k: int) -> list[T]:
        return self.rng.sample(list(items), min(k, len(items)))

    def fresh(self, pool: Sequence[str], taken: Sequence[str]) -> str | None:
        """A value of ``pool`` not in ``taken`` (case-insensitive), or None."""
        low = {t.strip().lower() for t in taken}
        free = [p for p in pool if p.lower() not in low]
        return self.pick(free) if free else None


@dataclass(frozen=True, slots=True)
class Recipe:
    """``compose`` returns None when the state does not allow the intent (e.g. no entity to edit)."""

    intent: str
    keywords: tuple[str, ...]
    compose: Callable[[RecipeCtx], Draft | None]


def recipe(intent: str, *keywords: str) -> Callable[[Callable[[RecipeCtx], Draft | None]], Recipe]:
    def wrap(fn: Callable[[RecipeCtx], Draft | None]) -> Recipe:
        return Recipe(intent, keywords, fn)

    return wrap


def goal_of(app: str, draft: Draft) -> Goal:
    checks = tuple(GoalCheck(app, name, tuple(args)) for name, args in draft.checks)
    return Goal(checks=checks, answer=draft.answer, status="valid")


def q(text: object) -> str:
    """A value quoted as the instructions quote names."""
    return f"'{text}'"


def nice_day(d: date) -> str:
    return f"{d.strftime('%B')} {d.day}, {d.year}"


def hhmm(hour: int, minute: int) -> str:
    return f"{hour % 12 or 12}:{minute:02d} {'AM' if hour < 12 else 'PM'}"


def joined(items: Sequence[str]) -> str:
    return ", ".join(items)
