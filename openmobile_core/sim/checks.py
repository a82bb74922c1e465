"""Machine-checkable goals: a named predicate of one app with JSON-able arguments, evaluated on a phone;
and the apps' checker vocabulary (typed parameters, docs, the entities they name) for prompts and
validation."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from openmobile_core.sim.app import App
from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.vocab import CheckerSpec, EntityKind, normal


@dataclass(frozen=True, slots=True)
class Check:
    """``Check("com.android.settings", "wifi_is", (False,))`` holds when Wi-Fi is off."""

    app: str
    name: str
    args: tuple[Any, ...] = ()

    def __call__(self, phone: Any) -> bool:
        fn = _checker(self.app, self.name)
        return bool(fn(phone.app_state(self.app), *self.args))

    def to_dict(self) -> dict[str, Any]:
        return {"app": self.app, "name": self.name, "args": list(self.args)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Check:
        check = cls(data["app"], data["name"], tuple(data.get("args", ())))
        _checker(check.app, check.name)
        return check


def _app(app: str) -> App:
    for a in all_apps():
        if a.package == app:
            return a
    raise KeyError(f"no simulated app {app!r}")


def _checker(app: str, name: str):
    table = _app(app).checkers()
    if name not in table:
        raise KeyError(f"{app} has no checker {name!r}; it has {', '.join(sorted(table))}")
    return table[name]


def is_simulated(app: str) -> bool:
    """Whether ``app`` is a simulated app with a checker vocabulary."""
    return any(a.package == app and a.vocabulary() for a in all_apps())


def available() -> dict[str, list[str]]:
    """Checker names per app package."""
    return {a.package: sorted(a.checkers()) for a in all_apps() if a.checkers()}


def vocabulary(app: str) -> tuple[CheckerSpec, ...]:
    """The app's checkers with typed parameters (``spec.to_dict()`` is JSON-able for a prompt)."""
    return _app(app).vocabulary()


def spec_of(app: str, name: str) -> CheckerSpec | None:
    return next((c for c in vocabulary(app) if c.name == name), None)


def entity_kinds(app: str) -> tuple[EntityKind, ...]:
    return _app(app).entity_kinds()


def entities(app: str, state_or_phone: Any) -> dict[str, list[tuple[Any, ...]]]:
    """The entities present per kind (``{"contact": [("Ava Chen",), …]}``) in the app's state."""
    state = _state(app, state_or_phone)
    return {k.kind: [tuple(key) for key in k.keys(state)] for k in entity_kinds(app)}


def entity_exists(app: str, kind: str, key: Sequence[Any], state_or_phone: Any) -> bool:
    want = tuple(normal(v) for v in key)
    return any(tuple(normal(v) for v in k) == want for k in entities(app, state_or_phone).get(kind, []))


def holds(app: str, name: str, args: Sequence[Any], state_or_phone: Any) -> bool:
    """Whether the checker ``name`` of ``app`` holds for ``args`` on a phone or on the app's state."""
    return bool(_checker(app, name)(_state(app, state_or_phone), *args))


def _state(app: str, state_or_phone: Any) -> Any:
    return state_or_phone.app_state(app) if hasattr(state_or_phone, "app_state") else state_or_phone
