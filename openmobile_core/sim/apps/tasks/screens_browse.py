"""Tasks' browsing screens: the task list, the filters drawer, search, the overflow menu and settings."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.tasks.state as D
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.tasks.state import Task, TasksState
from openmobile_core.sim.apps.tasks.widgets import new_args, task_row
from openmobile_core.sim.patterns import does, menu_screen, opens, search_screen, switch


def _main_key(c: Ctx) -> str:
    s: TasksState = c.state
    kind = s.filter if s.filter in D.FILTERS else "list"
    return kind + ("" if D.visible(s, c.now().date()) else "-empty")


def _search_hits(c: Ctx) -> list[Task]:
    s: TasksState = c.state
    q = c.form("query").strip().lower()
    hits = [t for t in s.tasks if q in t.title.lower() or (q and q in t.description.lower())]
    return sorted(hits, key=D.sort_key(s.sort))


def main(app: App) -> None:
    """The task list of the current filter or list, with chips and checkboxes."""

    @app.screen("main", state_key=_main_key)
    def build(c: Ctx) -> None:
        s: TasksState = c.state
        today = c.now().date()

        def choose(i: int) -> Callable[[], None]:
            return lambda: setattr(s, "filter", D.FILTERS[i])

        c.ui.app_bar(
            D.filter_label(s),
            actions=(
                ("filter", "Filters and lists", c.go("filters"), c.f("drawer")),
                ("search", "Search", c.go("search"), c.f("search")),
                ("more", "More options", c.go("menu"), c.f("more")),
            ),
        )
        selected = D.FILTERS.index(s.filter) if s.filter in D.FILTERS else None
        c.ui.chips([D.FILTER_LABELS[k] for k in D.FILTERS], selected, choose, func=c.f("chip"))
        tasks = D.visible(s, today)
        with c.ui.scroll("task_list"):
            if not tasks:
                c.ui.empty("No tasks here. Tap + to add one.")
            for t in tasks:
                task_row(c, t, "task", "complete")
            c.ui.spacer(200)  # room to scroll the last row above the FAB
        c.ui.fab("Add task", lambda: c.push("edit", **new_args(c)), func=c.f("add"))


def filters(app: App) -> None:
    """The drawer: filters and task lists with their counts."""

    @app.screen("filters")
    def build(c: Ctx) -> None:
        s: TasksState = c.state
        today = c.now().date()

        def show(flt: str) -> Callable[[], None]:
            def handler() -> None:
                s.filter = flt
                c.pop()

            return handler

        c.ui.app_bar("Tasks", back=c.back())
        with c.ui.scroll("drawer"):
            c.ui.header("Filters")
            for key in D.FILTERS:
                n = len([t for t in s.tasks if D.matches(s, t, key, today)])
                c.ui.row(
                    D.FILTER_LABELS[key],
                    on_click=show(key),
                    func=c.f("filter"),
                    rid="filter_row",
                    meta=str(n),
                    selected=s.filter == key,
                )
            c.ui.header("Lists")
            for name in s.lists:
                n = sum(t.list_name == name and not t.done for t in s.tasks)
                c.ui.row(
                    name,
                    on_click=show(f"list:{name}"),
                    func=c.f("list"),
                    rid="list_row",
                    icon="folder",
                    meta=str(n),
                    selected=s.filter == f"list:{name}",
                )
            c.ui.row(
                "Manage lists",
                on_click=lambda: (c.pop(), c.push("lists")),
                func=c.f("manage"),
                icon="settings",
            )


def search(app: App) -> None:
    """Search tasks by title or description."""
    search_screen(
        app,
        "search",
        bar_title="Search",
        label="Search tasks",
        hint="Search tasks",
        field_rid="search_field",
        hits=_search_hits,
        row=lambda c, t: task_row(c, t, "result", "complete"),
        no_hits="No matching tasks",
    )


def _clear(c: Ctx) -> None:
    c.state.tasks = [t for t in c.state.tasks if not t.done]
    c.pop()


def menu(app: App) -> None:
    """The task list's overflow menu: sort, clear completed, lists, settings."""
    menu_screen(
        app,
        "menu",
        items=[
            ("sort", opens("sort")),
            ("clear", does(_clear)),
            ("lists", opens("lists")),
            ("settings", opens("settings")),
        ],
    )


def settings(app: App) -> None:
    """The settings page: completed tasks, delete confirmation, new-task defaults."""

    @app.screen("settings")
    def build(c: Ctx) -> None:
        s: TasksState = c.state
        c.ui.app_bar("Settings", back=c.back())
        c.ui.header("Task list")
        switch(c, "Show completed tasks", "show_completed", "completed", subtitle="In My Tasks and in lists")
        switch(c, "Confirm delete", "confirm_delete", "confirm", subtitle="Ask before deleting a task")
        c.ui.header("New tasks")
        c.ui.row(
            "Default priority",
            D.PRIORITY_LABELS[s.default_priority],
            on_click=c.go("priority", target="default"),
            func=c.f("priority"),
        )
        c.ui.row(
            "Default list",
            s.default_list,
            on_click=c.go("list_choice", target="default"),
            func=c.f("list"),
        )
