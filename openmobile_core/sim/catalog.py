"""Ground-truth catalog: every app, screen template and functionality, with descriptions."""

from __future__ import annotations

from typing import Any

from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.system import SystemApp


def catalog() -> dict[str, Any]:
    apps = [*all_apps(), SystemApp()]
    out = []
    for app in apps:
        templates = []
        for screen in app.screens.values():
            templates.append(
                {
                    "id": screen.template_id,
                    "title": screen.title,
                    "kind": screen.kind,
                    "activity": screen.activity,
                    "overlay": screen.overlay,
                    "functionalities": [
                        {"id": f.id, "label": f.label, "description": f.description, "type": f.type}
                        for f in screen.functionalities
                    ],
                }
            )
        out.append({"package": app.package, "key": app.key, "label": app.label, "templates": templates})
    return {"apps": out}


def template_ids() -> set[str]:
    return {t["id"] for app in catalog()["apps"] for t in app["templates"]}


def functionality_ids() -> set[str]:
    return {f["id"] for app in catalog()["apps"] for t in app["templates"] for f in t["functionalities"]}


def template_of(state_id: str) -> str:
    """``settings.wifi#on+kbd`` → ``settings.wifi``."""
    return state_id.split("#", 1)[0].split("+", 1)[0]
