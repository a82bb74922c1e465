"""The registry of simulated apps: the launcher and the AndroidWorld-style apps, in icon order."""

from __future__ import annotations

import importlib

from openmobile_core.sim.app import App

# (module, class) in home-screen order.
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
            mod = importlib.import_module(f"{__name__}.{module}")
            apps.append(getattr(mod, cls)())
        _CACHE = apps
    return _CACHE


def user_packages() -> list[str]:
    return [a.package for a in all_apps() if a.key != "launcher"]
