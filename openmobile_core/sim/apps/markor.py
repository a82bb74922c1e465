"""Markor (``net.gsantner.markor``): a markdown notes app over a folder tree of .md and .txt files.

File browser (folders first, then files), editor with a multiline field, rendered view mode, create /
rename / move / delete / share dialogs, search by name, sort order and settings.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.markor_data import FOLDERS, seed_files
from openmobile_core.sim.apps.markor_dialogs import register_dialogs
from openmobile_core.sim.apps.markor_model import (
    SORTS,
    MarkorState,
    MdFile,
    file_at,
    files_in,
    find_file,
    render_markdown,
    search_files,
    size_label,
    subfolders,
    when_label,
)
from openmobile_core.sim.patterns import menu_screen, opens, search_screen, switch
from openmobile_core.sim.views import View

__all__ = ["MarkorApp", "MarkorState", "MdFile"]


class MarkorApp(App):
    package = "net.gsantner.markor"
    key = "markor"
    label = "Markor"
    launch_screen = "main"
    main_activity = ".activity.MainActivity"
    icon_color = (84, 110, 122)

    def initial_state(self, rng: random.Random, now: datetime) -> MarkorState:
        files = [
            MdFile(i + 1, folder, name, content, modified)
            for i, (folder, name, content, modified) in enumerate(seed_files(rng, now))
        ]
        return MarkorState(
            folders=list(FOLDERS),
            files=files,
            next_id=len(files) + 1,
            sort=rng.choice(["name", "name", "date"]),
            line_numbers=rng.random() < 0.3,
        )

    def register(self) -> None:
        S = MarkorState

        def open_file(c: Ctx, f: MdFile) -> Callable[[], None]:
            return c.go("viewer" if c.state.open_in_view else "editor", file=f.id)

        @self.screen(
            "main",
            title="Files",
            kind="list",
            funcs=[
                (
                    "folder",
                    "Folder",
                    "A folder of notes; tap to open it, long-press to rename or delete",
                    "data",
                ),
                (
                    "file",
                    "Note file",
                    "A note file with its modified date; tap to open it, long-press for options",
                    "data",
                ),
                ("new", "Create new file", "Create a new markdown or text file in this folder"),
                ("search", "Search", "Search files by name"),
                ("more", "More options", "Open the menu with new folder, sort and settings"),
            ],
            state_key=lambda c: (
                ""
                if subfolders(c.state, c.arg("folder", "")) or files_in(c.state, c.arg("folder", ""))
                else "empty"
            ),
        )
        def main(c: Ctx) -> None:
            s: S = c.state
            folder = c.arg("folder", "")
            c.ui.app_bar(
                folder.rsplit("/", 1)[-1] if folder else "Markor",
                back=c.back() if folder else None,
                actions=(
                    ("search", "Search", c.go("search"), c.f("search")),
                    ("more", "More options", c.go("menu", folder=folder), c.f("more")),
                ),
            )
            c.ui.fab("Create new file", c.go("new_file", folder=folder), func=c.f("new"))
            if folder and folder not in s.folders:
                c.ui.empty("This folder no longer exists")
                return
            subs, files = subfolders(s, folder), files_in(s, folder)
            if not subs and not files:
                c.ui.empty("This folder is empty")
                return
            with c.ui.scroll("file_list"):
                for sub in subs:
                    n = len(subfolders(s, sub)) + len(files_in(s, sub))
                    c.ui.row(
                        sub.rsplit("/", 1)[-1],
                        f"{n} item" + ("" if n == 1 else "s"),
                        on_click=c.go("main", folder=sub),
                        on_long_click=c.go("file_menu", folder=sub),
                        func=c.f("folder"),
                        icon="folder",
                        rid="folder_row",
                    )
                for f in files:
                    c.ui.row(
                        f.name,
                        when_label(f.modified),
                        on_click=open_file(c, f),
                        on_long_click=c.go("file_menu", file=f.id),
                        func=c.f("file"),
                        icon="file",
                        rid="file_row",
                        meta=size_label(f.content),
                    )
                c.ui.spacer(200)

        def here(c: Ctx) -> dict[str, str]:
            return {"folder": c.arg("folder", "")}

        menu_screen(
            self,
            "menu",
            items=[
                ("new_file", "New file", "Create a new file in this folder", opens("new_file", here)),
                (
                    "new_folder",
                    "New folder",
                    "Create a new folder inside this folder",
                    opens("new_folder", here),
                ),
                ("sort", "Sort by", "Choose how files are sorted", opens("sort")),
                ("settings", "Settings", "Open Markor settings", opens("settings")),
            ],
        )

        @self.screen(
            "editor",
            title="Edit file",
            kind="form",
            activity=".activity.DocumentActivity",
            funcs=[
                ("content", "File content", "Type or change the text of the file", "data"),
                ("save", "Save", "Save the changes to the file"),
                ("view", "View mode", "Show the file rendered as formatted, read-only text"),
            ],
            state_key=lambda c: "lines" if c.state.line_numbers else "",
        )
        def editor(c: Ctx) -> None:
            s: S = c.state
            f = find_file(s, c.arg("file"))
            if f is None:
                c.ui.app_bar("Edit file", back=c.back())
                c.ui.empty("This file was deleted")
                return

            def save() -> None:
                text = c.form("content", f.content)
                if text != f.content:
                    f.content = text
                    f.modified = c.now()

            def view() -> None:
                if s.auto_save:
                    save()
                c.replace("viewer", file=f.id)

            if s.auto_save:  # like Markor, edits are written as you type when auto-save is on
                save()
            c.ui.app_bar(
                f.name,
                back=c.back(),
                actions=(("note", "View mode", view, c.f("view")), ("check", "Save", save, c.f("save"))),
            )
            text = c.form("content", f.content)
            lines = text.count("\n") + 1
            fill = (c.ui.bottom - c.ui.y - 190) // 60 + 1  # the field fills the screen above the keyboard
            with c.ui.scroll("editor_scroll"):
                view_ = c.ui.field(
                    "content",
                    "Content",
                    value=f.content,
                    hint="Start writing…",
                    multiline=True,
                    lines=max(fill, lines + 1),
                    func=c.f("content"),
                )
                if s.line_numbers:
                    x1, y1, x2, y2 = view_.rect
                    view_.rect = (x1 + 96, y1, x2, y2)
                    line_h = int(T.BODY * 1.25)
                    shown = min(lines, (y2 - y1 - 16) // line_h)
                    c.ui.add(
                        View(
                            "text",
                            "android.widget.TextView",
                            (x1, y1 + 16, x1 + 80, y1 + 16 + line_h * shown),
                            text="\n".join(str(i + 1) for i in range(shown)),
                            rid=c.ui.rid("line_numbers"),
                            style={"size": T.BODY, "color": T.TEXT2, "align": "right"},
                        )
                    )

        @self.screen(
            "viewer",
            title="View file",
            kind="detail",
            activity=".activity.DocumentActivity",
            funcs=[
                ("content", "Rendered content", "The file shown as formatted markdown", "data"),
                ("edit", "Edit", "Switch to the editor to change the file"),
                ("more", "More options", "Rename, delete, move or share this file"),
            ],
        )
        def viewer(c: Ctx) -> None:
            s: S = c.state
            f = find_file(s, c.arg("file"))
            if f is None:
                c.ui.app_bar("View file", back=c.back())
                c.ui.empty("This file was deleted")
                return
            c.ui.app_bar(
                f.name,
                back=c.back(),
                actions=(
                    ("edit", "Edit", lambda: c.replace("editor", file=f.id), c.f("edit")),
                    ("more", "More options", c.go("file_menu", file=f.id), c.f("more")),
                ),
            )
            with c.ui.scroll("preview"):
                if not f.content.strip():
                    c.ui.empty("This file is empty")
                for text, size, bold, color in render_markdown(f.content):
                    if text == "---":
                        c.ui.spacer(20)
                        c.ui.divider()
                        c.ui.spacer(20)
                    elif not text:
                        c.ui.spacer(24)
                    else:
                        c.ui.text(
                            text, size=size, bold=bold, color=color, h=int(size * 1.5), func=c.f("content")
                        )
                c.ui.spacer(60)

        def found(c: Ctx) -> list[MdFile]:
            return search_files(c.state, c.form("query"))

        def result(c: Ctx, f: MdFile) -> None:
            c.ui.row(
                f.name,
                f"in {f.folder or 'Markor'}",
                on_click=open_file(c, f),
                func=c.f("result"),
                icon="file",
                rid="result",
            )

        search_screen(
            self,
            "search",
            title="Search files",
            funcs=[
                ("query", "Search field", "Type part of a file name to find it in any folder"),
                ("clear", "Clear search", "Clear the search text"),
                ("result", "Matching file", "A file whose name matches; tap to open it", "data"),
            ],
            state_key=lambda c: "" if not c.form("query").strip() else ("hits" if found(c) else "none"),
            bar_title="Search files",
            label="Search",
            hint="Search by file name",
            hits=found,
            row=result,
            no_hits="No matching files",
            typed_only=True,
        )

        @self.screen(
            "settings",
            title="Settings",
            kind="settings",
            activity=".activity.SettingsActivity",
            funcs=[
                ("line_numbers", "Show line numbers", "Show or hide line numbers in the editor"),
                ("auto_save", "Auto-save", "Save files automatically while editing"),
                ("view_mode", "Open in view mode", "Open files in view mode instead of the editor"),
                ("default_ext", "Default file extension", "Choose the extension new files get"),
                ("sort", "Sort order", "Choose how files are sorted"),
                ("version", "Version", "The installed Markor version", "data"),
            ],
        )
        def settings(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Settings", back=c.back())
            with c.ui.scroll("settings_list"):
                c.ui.header("Editor")
                switch(c, "Show line numbers", "line_numbers", "line_numbers")
                switch(c, "Auto-save", "auto_save", "auto_save", subtitle="Save while typing")
                switch(
                    c, "Open in view mode", "open_in_view", "view_mode", subtitle="Show files rendered first"
                )
                c.ui.header("Files")
                c.ui.row(
                    "Default file extension",
                    s.default_ext,
                    on_click=c.go("default_ext"),
                    func=c.f("default_ext"),
                )
                c.ui.row("Sort order", dict(SORTS)[s.sort], on_click=c.go("sort"), func=c.f("sort"))
                c.ui.header("About")
                c.ui.row("Version", "2.11.1", func=c.f("version"))

        register_dialogs(self)

    def checkers(self) -> dict[str, Callable[..., bool]]:
        return {
            "file_exists": lambda s, path: file_at(s, path) is not None,
            "file_absent": lambda s, path: file_at(s, path) is None,
            "folder_exists": lambda s, path: path.strip("/") in s.folders,
            "folder_absent": lambda s, path: path.strip("/") not in s.folders,
            "file_contains": lambda s, path, text: (f := file_at(s, path)) is not None and text in f.content,
            "file_content_is": lambda s, path, text: (
                (f := file_at(s, path)) is not None and f.content.strip() == text.strip()
            ),
            "file_in_folder": lambda s, name, folder: any(
                f.name == name and f.folder == folder.strip("/") for f in s.files
            ),
            "file_count_in": lambda s, folder, n: len(files_in(s, folder.strip("/"))) == n,
            "line_numbers_is": lambda s, on: s.line_numbers == on,
            "auto_save_is": lambda s, on: s.auto_save == on,
            "default_ext_is": lambda s, ext: s.default_ext == ext,
            "sort_is": lambda s, order: s.sort == order,
        }
