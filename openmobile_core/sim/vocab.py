"""The checker vocabulary's records: a checker's typed parameters, its doc, the entities it names, and
the entity kinds an app can list from its state (below the apps, so their ``checks.py`` can use them)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import date
from typing import Any, Literal

ParamType = Literal["str", "int", "bool", "float", "date", "str_list", "choice"]


@dataclass(frozen=True, slots=True)
class Param:
    """One positional argument of a checker. ``date`` is an ISO ``YYYY-MM-DD`` string; ``choice`` takes
    one of ``choices``; an ``optional`` parameter may be left out (only trailing ones are)."""

    name: str
    type: ParamType = "str"
    choices: tuple[Any, ...] = ()
    optional: bool = False

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is not a well-typed argument for this parameter (None when it is)."""
        if value is None and self.optional:
            return None
        ok = {
            "str": lambda v: isinstance(v, str),
            "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
            "bool": lambda v: isinstance(v, bool),
            "float": lambda v: isinstance(v, int | float) and not isinstance(v, bool),
            "date": _is_iso_date,
            "str_list": lambda v: isinstance(v, list | tuple) and all(isinstance(x, str) for x in v),
            "choice": lambda v: v in self.choices and type(v) in {type(c) for c in self.choices},
        }[self.type]
        if ok(value):
            return None
        want = f"one of {list(self.choices)}" if self.type == "choice" else self.type
        return f"argument {self.name!r} must be {want}, got {value!r}"

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "type": self.type}
        if self.choices:
            out["choices"] = list(self.choices)
        if self.optional:
            out["optional"] = True
        return out


def _is_iso_date(value: Any) -> bool:
    if not isinstance(value, str):
        return False
    try:
        return date.fromisoformat(value).isoformat() == value
    except ValueError:
        return False


@dataclass(frozen=True, slots=True)
class EntityRef:
    """The parameters of a checker that name one entity of ``kind`` (an alarm is named by hour and
    minute). ``must_exist``: the entity must be in the task's initial state (editing, deleting, asking
    about it); False when the checker states that the entity exists afterwards (creating it)."""

    kind: str
    params: tuple[str, ...]
    must_exist: bool = True


@dataclass(frozen=True, slots=True)
class EntityKind:
    """How to list one kind of entity from the app state: ``keys(state)`` gives one tuple per entity,
    in the order of the ``EntityRef.params`` that name it; names compare case-insensitively."""

    kind: str
    doc: str
    keys: Callable[[Any], Sequence[tuple[Any, ...]]] = field(compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class CheckerSpec:
    """A named pure predicate ``fn(state, *args) -> bool`` with its typed parameters and one-line doc."""

    name: str
    doc: str
    params: tuple[Param, ...]
    fn: Callable[..., bool] = field(compare=False, repr=False)
    entity: EntityRef | None = None

    def arg_problems(self, args: Sequence[Any]) -> list[str]:
        """Why ``args`` do not fit the parameters (empty when they do)."""
        required = sum(not p.optional for p in self.params)
        if not required <= len(args) <= len(self.params):
            n = str(required) if required == len(self.params) else f"{required}–{len(self.params)}"
            return [f"{self.name} takes {n} arguments ({self.signature()}), got {len(args)}"]
        return [m for p, v in zip(self.params, args, strict=False) if (m := p.problem(v)) is not None]

    def entity_key(self, args: Sequence[Any]) -> tuple[Any, ...] | None:
        if self.entity is None:
            return None
        index = {p.name: i for i, p in enumerate(self.params)}
        return tuple(normal(args[index[n]]) for n in self.entity.params)

    def signature(self) -> str:
        return ", ".join(f"{p.name}{'?' if p.optional else ''}: {p.type}" for p in self.params)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "name": self.name,
            "doc": self.doc,
            "params": [p.to_dict() for p in self.params],
        }
        if self.entity is not None:
            out["entity"] = {
                "kind": self.entity.kind,
                "params": list(self.entity.params),
                "must_exist": self.entity.must_exist,
            }
        return out


def normal(value: Any) -> Any:
    """Entity names as the checkers compare them: trimmed, single-spaced, case-insensitive."""
    return " ".join(value.lower().split()) if isinstance(value, str) else value


def same(a: str, b: str) -> bool:
    """Whether two entity names are the same as the checkers (and ``sim.checks.entity_exists``) see it."""
    return normal(a) == normal(b)


def P(name: str, type: ParamType = "str", *, optional: bool = False) -> Param:
    return Param(name, type, optional=optional)


def C(name: str, choices: Sequence[Any], *, optional: bool = False) -> Param:
    """A parameter that takes one of ``choices``."""
    return Param(name, "choice", tuple(choices), optional)


def spec(
    name: str,
    doc: str,
    fn: Callable[..., bool],
    *params: Param,
    entity: EntityRef | None = None,
) -> CheckerSpec:
    return CheckerSpec(name, doc, tuple(params), fn, entity)


def uses(kind: str, *params: str) -> EntityRef:
    """The checker operates on an existing entity of ``kind``."""
    return EntityRef(kind, params, True)


def makes(kind: str, *params: str) -> EntityRef:
    """The checker states the entity exists afterwards (a goal may create it)."""
    return EntityRef(kind, params, False)
