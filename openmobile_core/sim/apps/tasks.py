"""Tasks (``org.tasks``): task list with filters, completion checkboxes, search, lists and settings.

Tasks (title, description, due date, priority, completed, list) and their seeding, filters, sorting
and checkers live in ``tasks_data``; the editor, due-date picker and dialogs in ``tasks_forms``.
This module holds the app class and the browsing screens.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps import tasks_data as D
from openmobile_core.sim.apps import tasks_forms as F
from openmobile_core.sim.apps.tasks_data import Task, TasksState
from openmobile_core.sim.patterns import confirm_dialog, does, menu_screen, opens, search_screen, switch

S = TasksState
PRIORITY_META = {"high": "High", "medium": "Medium", "low": "Low", "none": ""}
PRIORITY_COLORS = {"high": (229, 57, 53), "medium": (245, 124, 0), "low": (30, 136, 229)}


def _main_key(c: Ctx) -> str:
    s: S = c.state
    kind = s.filter if s.filter in D.FILTERS else "list"
    return kind + ("" if D.visible(s, c.now().date()) else "-empty")


def _search_hits(c: Ctx) -> list[Task]:
    s: S = c.state
    q = c.form("query").strip().lower()
    hits = [t for t in s.tasks if q in t.title.lower() or (q and q in t.description.lower())]
    return sorted(hits, key=D.sort_key(s.sort))


def _task_row(c: Ctx, t: Task, row_func: str, check_func: str) -> None:
    def toggle() -> None:
        t.done = not t.done

    in_list = c.screen.id == "main" and c.state.filter.startswith("list:")
    row = c.ui.row(
        t.title,
        D.subtitle(t, c.now().date(), show_list=not in_list),
        on_click=c.go("edit", **F.edit_args(t)),
        func=c.f(row_func),
        rid="task_row",
        trailing="checkbox",
        checked=t.done,
        on_toggle=toggle,
        trailing_func=c.f(check_func),
        meta=PRIORITY_META[t.priority],
        desc=f"{t.title}, priority {D.PRIORITY_LABELS[t.priority].lower()}",
    )
    for child in row.children:  # the priority label is coloured like Tasks.org's checkboxes
        if child.rid.endswith(":id/meta"):
            child.style.update(color=PRIORITY_COLORS[t.priority], bold=True)


class TasksApp(App):
    package = "org.tasks"
    key = "tasks"
    label = "Tasks"
    launch_screen = "main"
    main_activity = "com.todoroo.astrid.activity.MainActivity"
    icon_color = (33, 150, 243)

    def initial_state(self, rng: random.Random, now: datetime) -> TasksState:
        return D.seed_state(rng, now)

    def checkers(self) -> dict[str, Callable[..., bool]]:
        return D.checkers()

    def register(self) -> None:
        self._browse()
        self._lists()
        F.register_editor(self)
        F.register_dialogs(self)

    def _browse(self) -> None:
        @self.screen(
            "main",
            title="Task list",
            kind="list",
            funcs=[
                ("task", "Task", "A task with its due date, list and priority; open it to edit", "data"),
                ("complete", "Complete", "Mark the task as completed, or as not completed again"),
                ("chip", "Filter chips", "Show My Tasks, Today, Upcoming or Completed tasks"),
                ("drawer", "Filters and lists", "Open the drawer with all filters and task lists"),
                ("search", "Search", "Search tasks by title or description"),
                ("more", "More options", "Open the menu with Sort, Clear completed, Lists and Settings"),
                ("add", "Add task", "Create a new task"),
            ],
            state_key=_main_key,
        )
        def main(c: Ctx) -> None:
            s: S = c.state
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
                    _task_row(c, t, "task", "complete")
                c.ui.spacer(200)  # room to scroll the last row above the FAB
            c.ui.fab("Add task", lambda: c.push("edit", **F.new_args(c)), func=c.f("add"))

        @self.screen(
            "filters",
            title="Filters and lists",
            kind="list",
            funcs=[
                ("filter", "Filter", "Show the tasks of this filter: My Tasks, Today, Upcoming or Completed"),
                ("list", "Task list", "Show the open tasks of this task list", "data"),
                ("manage", "Manage lists", "Create, rename or delete task lists"),
            ],
        )
        def filters(c: Ctx) -> None:
            s: S = c.state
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

        search_screen(
            self,
            "search",
            title="Search tasks",
            funcs=[
                ("query", "Search field", "Type part of a task's title or description to filter the tasks"),
                ("clear", "Clear", "Clear the search text"),
                ("result", "Task", "A matching task; open it to edit", "data"),
                ("complete", "Complete", "Mark the matching task as completed or not completed"),
            ],
            state_key=lambda c: "" if _search_hits(c) else "none",
            bar_title="Search",
            label="Search tasks",
            hint="Search tasks",
            field_rid="search_field",
            hits=_search_hits,
            row=lambda c, t: _task_row(c, t, "result", "complete"),
            no_hits="No matching tasks",
        )

        def clear(c: Ctx) -> None:
            c.state.tasks = [t for t in c.state.tasks if not t.done]
            c.pop()

        menu_screen(
            self,
            "menu",
            items=[
                (
                    "sort",
                    "Sort",
                    "Choose how tasks are ordered: by due date, priority or title",
                    opens("sort"),
                ),
                ("clear", "Clear completed", "Delete all completed tasks", does(clear)),
                ("lists", "Manage lists", "Create, rename or delete task lists", opens("lists")),
                ("settings", "Settings", "Open the Tasks settings", opens("settings")),
            ],
        )

        @self.screen(
            "settings",
            title="Settings",
            kind="settings",
            activity="org.tasks.preferences.MainPreferences",
            funcs=[
                ("completed", "Show completed tasks", "Show or hide completed tasks in My Tasks and lists"),
                ("confirm", "Confirm delete", "Ask for confirmation before deleting a task"),
                ("priority", "Default priority", "Choose the priority new tasks get"),
                ("list", "Default list", "Choose the list new tasks are added to"),
            ],
        )
        def settings(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Settings", back=c.back())
            c.ui.header("Task list")
            switch(
                c, "Show completed tasks", "show_completed", "completed", subtitle="In My Tasks and in lists"
            )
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

    def _lists(self) -> None:
        @self.screen(
            "lists",
            title="Manage lists",
            kind="list",
            funcs=[
                (
                    "list",
                    "Task list",
                    "A task list with its number of open tasks; rename or delete it",
                    "data",
                ),
                ("new", "New list", "Create a new task list"),
            ],
        )
        def lists(c: Ctx) -> None:
            s: S = c.state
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

        @self.screen(
            "list_name",
            title="List name",
            kind="dialog",
            overlay=True,
            funcs=[
                ("name", "List name", "Type the task list's name"),
                ("save", "Save", "Create the list, or save its new name"),
                ("delete", "Delete list", "Delete this list and its tasks"),
                ("cancel", "Cancel", "Close without changes"),
            ],
        )
        def list_name(c: Ctx) -> None:
            s: S = c.state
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
                fields=[
                    dict(key="name", label="List name", value=old or "", func=c.f("name"), on_submit=save)
                ],
                buttons=buttons,
            )

        def doomed(c: Ctx) -> str:
            n = sum(t.list_name == c.arg("name") for t in c.state.tasks)
            return f"The list and its {n} task{'s' if n != 1 else ''} will be deleted."

        confirm_dialog(
            self,
            "delete_list",
            title="Delete list",
            confirm="Delete the list and all of its tasks",
            cancel="Keep the list",
            heading=lambda c: f'Delete "{c.arg("name")}"?',
            message=doomed,
            on_confirm=lambda c: D.delete_list(c.state, c.arg("name")),
        )
