"""Tasks' list management: the lists page, the list name dialog and the delete-list confirmation."""

from __future__ import annotations

import openmobile_core.sim.apps.tasks.state as D
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.tasks.state import TasksState
from openmobile_core.sim.patterns import confirm_dialog


def lists(app: App) -> None:
    """The task lists with their open-task counts."""

    @app.screen("lists")
    def build(c: Ctx) -> None:
        s: TasksState = c.state
        c.ui.app_bar("Lists", back=c.back())
        with c.ui.scroll("lists"):
            for name in s.lists:
                n = sum(t.list_name == name and not t.done for t in s.tasks)
                count = f"{n} open task{'s' if n != 1 else ''}"
                c.ui.row(
                    name,
                    f"Default list · {count}" if name == "Inbox" else count,
                    on_click=None if name == "Inbox" else c.go("list_name", name=name),
                    func=c.f("list"),
                    icon="folder",
                    rid="list_row",
                )
            c.ui.row("New list", on_click=c.go("list_name", name=None), func=c.f("new"), icon="plus")
        c.ui.fab("New list", c.go("list_name", name=None), func=c.f("new"))


def list_name(app: App) -> None:
    """The dialog naming a new list or renaming (or deleting) one."""

    @app.screen("list_name")
    def build(c: Ctx) -> None:
        s: TasksState = c.state
        old = c.arg("name")

        def save() -> None:
            name = c.form("name").strip()[:24]
            clash = any(n.lower() == name.lower() and n != old for n in s.lists)
            if not name or clash:
                return
            if old is None:
                s.lists.append(name)
            elif old in s.lists:
                D.rename_list(s, old, name)
            c.pop()

        buttons = [("Cancel", c.back(), c.f("cancel")), ("Save", save, c.f("save"))]
        if old is not None:
            buttons.insert(0, ("Delete", lambda: c.replace("delete_list", name=old), c.f("delete")))
        c.ui.dialog(
            "New list" if old is None else "Edit list",
            fields=[dict(key="name", label="List name", value=old or "", func=c.f("name"), on_submit=save)],
            buttons=buttons,
        )


def _doomed(c: Ctx) -> str:
    n = sum(t.list_name == c.arg("name") for t in c.state.tasks)
    return f"The list and its {n} task{'s' if n != 1 else ''} will be deleted."


def delete_list(app: App) -> None:
    """The confirmation before deleting a list with its tasks."""
    confirm_dialog(
        app,
        "delete_list",
        heading=lambda c: f'Delete "{c.arg("name")}"?',
        message=_doomed,
        on_confirm=lambda c: D.delete_list(c.state, c.arg("name")),
    )
