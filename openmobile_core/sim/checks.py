"""Machine-checkable goals: a named predicate of one app with JSON-able arguments, evaluated on a phone."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from openmobile_core.sim.apps import all_apps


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


def _checker(app: str, name: str):
    for a in all_apps():
        if a.package == app:
            table = a.checkers()
            if name not in table:
                raise KeyError(f"{app} has no checker {name!r}; it has {', '.join(sorted(table))}")
            return table[name]
    raise KeyError(f"no simulated app {app!r}")


def available() -> dict[str, list[str]]:
    """Checker names per app package."""
    return {a.package: sorted(a.checkers()) for a in all_apps() if a.checkers()}
