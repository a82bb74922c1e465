"""The offline generator's task recipes, per simulated app package (one module per app, loaded on first
use so that a real-device run never imports the simulator)."""

from __future__ import annotations

import importlib

from openmobile_core.llm.offline.recipes.base import Draft, Recipe, RecipeCtx, goal_of

MODULES: dict[str, str] = {
    "com.android.settings": "settings",
    "com.google.android.deskclock": "clock",
    "com.google.android.contacts": "contacts",
    "com.simplemobiletools.calendar.pro": "calendar",
    "org.tasks": "tasks",
    "net.gsantner.markor": "markor",
    "com.arduia.expense": "expense",
    "com.simplemobiletools.smsmessenger": "sms",
}


def recipes_for(app: str) -> tuple[Recipe, ...]:
    """The recipes of a simulated app package; () for any other app."""
    module = MODULES.get(app)
    if module is None:
        return ()
    return importlib.import_module(f"{__name__}.{module}").RECIPES


__all__ = ["MODULES", "Draft", "Recipe", "RecipeCtx", "goal_of", "recipes_for"]
