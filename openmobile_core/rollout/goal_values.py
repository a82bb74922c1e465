"""What the offline planner knows of a goal: the values its checks and instruction name, how a screen
shows them, and which form field each is meant for (by the words of the checker parameter it fills)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from openmobile_core.sim.checks import spec_of
from openmobile_core.store.records.tasks import Goal
from openmobile_core.ui.element import UIElement

_QUOTED = re.compile(r"'([^']{2,80})'")


def norm(text: str) -> str:
    """Texts as the planner compares them: case-folded, single-spaced, trimmed."""
    return " ".join(text.lower().split())


@dataclass(frozen=True, slots=True)
class Typed:
    """A string the search may type, with the words naming where it goes (the checker's parameter)."""

    text: str
    tags: frozenset[str]


@dataclass(frozen=True, slots=True)
class GoalSpec:
    """What the search aims at and the strings it may type: the goal's checks and answer, the goal
    values (from check arguments and the instruction's quoted names) and their typed renderings."""

    app: str
    app_label: str
    goal: Goal
    values: tuple[str, ...]  # normalised, to look for on screen and in fields
    typed: tuple[Typed, ...]  # what may be typed into a focused empty field

    @classmethod
    def of(cls, app: str, app_label: str, goal: Goal, instruction: str = "") -> GoalSpec:
        raw: list[str] = []
        typed: list[tuple[str, set[str]]] = []
        for check in goal.checks:
            spec = spec_of(check.app, check.name)
            names = [p.name for p in spec.params] if spec is not None else []
            for i, arg in enumerate(check.args):
                param = names[i] if i < len(names) else ""
                tags = set(_words(param))
                if not tags or tags & _GENERIC:  # "text", "value": the checker's name says which
                    tags |= set(_words(check.name)) - _PLAIN
                entity = spec.entity if spec is not None else None
                if entity is not None and entity.must_exist and param in entity.params:
                    # The name of an entity that exists already is searched for, not entered into
                    # a form: typing it is no progress (a check creating it tags it).
                    tags = set()
                _collect(arg, tags, raw, typed)
            raw.extend(_clock_texts(names, check.args))
        for quoted in _QUOTED.findall(instruction):
            _collect(quoted, set(), raw, typed)
        values = tuple(dict.fromkeys(norm(v) for v in raw if norm(v)))
        merged: dict[str, set[str]] = {}
        for text, tags in typed:
            if text.strip():
                merged.setdefault(text, set()).update(tags)
        return cls(app, app_label, goal, values, tuple(Typed(t, frozenset(g)) for t, g in merged.items()))


# Words of checker names that say nothing about which field a value goes in.
_PLAIN = frozenset(
    {"is", "exists", "absent", "has", "in", "of", "the", "count", "with", "on", "to", "contains"}
)
_GENERIC = frozenset({"text", "value", "n", "level", "on"})


def _clock_texts(names: list[str], args: tuple[Any, ...]) -> list[str]:
    """How a screen shows an (hour, minute) pair the checker names: 10:05 PM and 22:05."""
    pairs = dict(zip(names, args, strict=False))
    hour, minute = pairs.get("hour"), pairs.get("minute")
    if not isinstance(hour, int) or not isinstance(minute, int):
        return []
    return [f"{hour % 12 or 12}:{minute:02d} {'AM' if hour < 12 else 'PM'}", f"{hour:02d}:{minute:02d}"]


def _words(text: str) -> list[str]:
    return [w for w in re.split(r"[^a-z0-9]+", text.lower()) if w]


def _collect(arg: Any, tags: set[str], raw: list[str], typed: list[tuple[str, set[str]]]) -> None:
    if isinstance(arg, bool) or arg is None:
        return
    if isinstance(arg, list | tuple):
        for item in arg:
            _collect(item, tags, raw, typed)
    elif isinstance(arg, int):
        texts = [str(arg), f"{arg:02d}"] + ([str(arg % 12 or 12)] if "hour" in tags else [])
        typed.extend((t, tags) for t in dict.fromkeys(texts))
    elif isinstance(arg, float):
        texts = [f"{arg:.2f}", str(arg)] + ([str(int(arg))] if arg.is_integer() else [])
        typed.extend((t, tags) for t in texts)
        raw.append(f"{arg:.2f}")
    elif isinstance(arg, str):
        raw.append(arg)
        typed.append((arg, tags))
        if "/" in arg:  # a path: its folders and file name are what screens show
            parts = [p for p in arg.split("/") if p]
            raw.extend(parts)
            typed.extend((p, tags) for p in parts)
        words = arg.split()
        if "name" in tags and 1 < len(words) <= 4:  # a person's name split over first/last fields
            typed.append((words[0], tags | {"first", "given"}))
            typed.append((" ".join(words[1:]), tags | {"last", "surname", "family"}))


def field_words(field: UIElement) -> set[str]:
    """The words naming a field: its id, hint and content-desc."""
    words = set(_words(field.resource_id.rsplit("/", 1)[-1])) | set(_words(field.hint))
    return words | set(_words(field.content_desc))


def fits(field: UIElement, spec: GoalSpec) -> int:
    """+1 when the field holds a goal string meant for it (its parameter words name the field), −1
    when it holds something else though a goal string is meant for it (another contact's form), 0
    otherwise: a query typed into a search box is not progress by itself."""
    meant = meant_for(field_words(field), spec.typed)
    if not meant:
        return 0
    text = norm(field.text)
    return 1 if any(norm(t.text) == text for t in meant) else -1


def meant_for(words: set[str], typed: tuple[Typed, ...] | list[Typed]) -> list[Typed]:
    """The strings whose parameter words overlap the field's most (none when nothing overlaps)."""
    overlap = [(len(t.tags & words), t) for t in typed]
    best = max((n for n, _ in overlap), default=0)
    return [t for n, t in overlap if n == best and n > 0]


def to_type(field: UIElement, elements: tuple[UIElement, ...], spec: GoalSpec) -> list[str]:
    """The goal strings for an empty focused field: those whose parameter words name the field (its
    id, hint or label), else all of them; never one another field already holds."""
    filled = {norm(e.text) for e in elements if e.is_editable and e.text}
    free = [t for t in spec.typed if norm(t.text) not in filled]
    fitting = [t.text for t in meant_for(field_words(field), free)]
    return fitting or [t.text for t in free]
