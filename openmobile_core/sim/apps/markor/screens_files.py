"""Markor's file browser: the folder list, its overflow menu and the search by file name."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.markor.state import (
    MarkorState,
    MdFile,
    files_in,
    search_files,
    size_label,
    subfolders,
    when_label,
)
from openmobile_core.sim.apps.markor.widgets import open_file
from openmobile_core.sim.patterns import menu_screen, opens, search_screen


def main(app: App) -> None:
    """A folder's contents: subfolders first, then files."""

    @app.screen(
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
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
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


def _here(c: Ctx) -> dict[str, str]:
    return {"folder": c.arg("folder", "")}


def menu(app: App) -> None:
    """The file browser's overflow menu: new file or folder, sort, settings."""
    menu_screen(
        app,
        "menu",
        items=[
            ("new_file", "New file", "Create a new file in this folder", opens("new_file", _here)),
            (
                "new_folder",
                "New folder",
                "Create a new folder inside this folder",
                opens("new_folder", _here),
            ),
            ("sort", "Sort by", "Choose how files are sorted", opens("sort")),
            ("settings", "Settings", "Open Markor settings", opens("settings")),
        ],
    )


def _found(c: Ctx) -> list[MdFile]:
    return search_files(c.state, c.form("query"))


def _result(c: Ctx, f: MdFile) -> None:
    c.ui.row(
        f.name,
        f"in {f.folder or 'Markor'}",
        on_click=open_file(c, f),
        func=c.f("result"),
        icon="file",
        rid="result",
    )


def search(app: App) -> None:
    """Search files by name in every folder."""
    search_screen(
        app,
        "search",
        title="Search files",
        funcs=[
            ("query", "Search field", "Type part of a file name to find it in any folder"),
            ("clear", "Clear search", "Clear the search text"),
            ("result", "Matching file", "A file whose name matches; tap to open it", "data"),
        ],
        state_key=lambda c: "" if not c.form("query").strip() else ("hits" if _found(c) else "none"),
        bar_title="Search files",
        label="Search",
        hint="Search by file name",
        hits=_found,
        row=_result,
        no_hits="No matching files",
        typed_only=True,
    )
