"""The offline generator's task recipes, per simulated app package (one module per app)."""

from __future__ import annotations

from openmobile_core.llm.offline.recipes import (
    calendar,
    clock,
    contacts,
    expense,
    markor,
    settings,
    sms,
    tasks,
)
from openmobile_core.llm.offline.recipes.base import Draft, Recipe, RecipeCtx, goal_of

RECIPES: dict[str, tuple[Recipe, ...]] = {
    "com.android.settings": settings.RECIPES,
    "com.google.android.deskclock": clock.RECIPES,
    "com.google.android.contacts": contacts.RECIPES,
    "com.simplemobiletools.calendar.pro": calendar.RECIPES,
    "org.tasks": tasks.RECIPES,
    "net.gsantner.markor": markor.RECIPES,
    "com.arduia.expense": expense.RECIPES,
    "com.simplemobiletools.smsmessenger": sms.RECIPES,
}

__all__ = ["RECIPES", "Draft", "Recipe", "RecipeCtx", "goal_of"]
