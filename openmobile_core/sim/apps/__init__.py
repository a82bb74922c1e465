"""The registry of simulated apps: the launcher and the AndroidWorld-style apps, in icon order."""

from __future__ import annotations

import importlib

from openmobile_core.sim.app import App

# (module, class) in home-screen order. An app whose module is missing is skipped so that apps
# can land one at a time; the catalog test pins the full set.
APP_MODULES: list[tuple[str, str]] = [
    ("launcher", "Launcher"),
    ("settings", "SettingsApp"),
    ("clock", "ClockApp"),
    ("contacts", "ContactsApp"),
    ("calendar", "CalendarApp"),
    ("tasks", "TasksApp"),
    ("markor", "MarkorApp"),
    ("expense", "ExpenseApp"),
    ("sms", "SmsApp"),
]

_CACHE: list[App] | None = None


def all_apps() -> list[App]:
    """One shared instance per app class (apps hold no per-phone state; phones hold that)."""
    global _CACHE
    if _CACHE is None:
        apps = []
        for module, cls in APP_MODULES:
            try:
                mod = importlib.import_module(f"{__name__}.{module}")
            except ModuleNotFoundError as exc:
                if exc.name == f"{__name__}.{module}":
                    continue
                raise
            apps.append(getattr(mod, cls)())
        _CACHE = apps
    return _CACHE


def user_packages() -> list[str]:
    return [a.package for a in all_apps() if a.key != "launcher"]
