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
            ("new_file", opens("new_file", _here)),
            ("new_folder", opens("new_folder", _here)),
            ("sort", opens("sort")),
            ("settings", opens("settings")),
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
        bar_title="Search files",
        label="Search",
        hint="Search by file name",
        hits=_found,
        row=_result,
        no_hits="No matching files",
        typed_only=True,
    )
