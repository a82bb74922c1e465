"""Markor's dialogs and context menu: create file/folder, rename, delete, move, share, sort, extension."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.markor_model import (
    EXTS,
    SORTS,
    MarkorState,
    MdFile,
    find_file,
    join_path,
    move_folder,
    name_error,
    parent_of,
)


def register_dialogs(app: App) -> None:
    """Register the overlay screens on ``app`` (called from ``MarkorApp.register``)."""
    S = MarkorState

    @app.screen(
        "new_file",
        title="Create new file",
        kind="dialog",
        overlay=True,
        funcs=[
            ("type", "File type", "Choose markdown (.md) or plain text (.txt) for the new file"),
            ("name", "Name", "Type the name of the new file"),
            ("create", "OK", "Create the file and open it in the editor"),
            ("cancel", "Cancel", "Close without creating a file"),
        ],
    )
    def new_file(c: Ctx) -> None:
        s: S = c.state
        folder = c.arg("folder", "")
        ext = c.arg("ext") or s.default_ext

        def create() -> None:
            name = c.form("name").strip()
            if not name.lower().endswith(EXTS):
                name += ext
            error = name_error(s, folder, name)
            if error:
                c.set_arg("error", error)
                return
            f = MdFile(s.next_id, folder, name, "", c.now())
            s.next_id += 1
            s.files.append(f)
            c.replace("editor", file=f.id)

        c.ui.dialog(
            "Create new file",
            message=c.arg("error", ""),
            items=[
                ("Markdown (.md)", lambda: c.set_arg("ext", ".md"), c.f("type")),
                ("Plain text (.txt)", lambda: c.set_arg("ext", ".txt"), c.f("type")),
            ],
            choice=EXTS.index(ext),
            fields=[dict(key="name", label="Name", hint="File name", func=c.f("name"), on_submit=create)],
            buttons=[("Cancel", c.back(), c.f("cancel")), ("OK", create, c.f("create"))],
        )

    @app.screen(
        "new_folder",
        title="Create new folder",
        kind="dialog",
        overlay=True,
        funcs=[
            ("name", "Folder name", "Type the name of the new folder"),
            ("create", "OK", "Create the folder"),
            ("cancel", "Cancel", "Close without creating a folder"),
        ],
    )
    def new_folder(c: Ctx) -> None:
        s: S = c.state
        folder = c.arg("folder", "")

        def create() -> None:
            name = c.form("name").strip()
            error = name_error(s, folder, name)
            if error:
                c.set_arg("error", error)
                return
            s.folders.append(join_path(folder, name))
            c.pop()

        c.ui.dialog(
            "Create new folder",
            message=c.arg("error", ""),
            fields=[dict(key="name", label="Folder name", func=c.f("name"), on_submit=create)],
            buttons=[("Cancel", c.back(), c.f("cancel")), ("OK", create, c.f("create"))],
        )

    @app.screen(
        "file_menu",
        title="File options",
        kind="menu",
        overlay=True,
        funcs=[
            ("rename", "Rename", "Rename the selected file or folder"),
            ("delete", "Delete", "Delete the selected file or folder"),
            ("move", "Move", "Move the selected file to another folder"),
            ("share", "Share", "Share the selected file or copy its text"),
        ],
    )
    def file_menu(c: Ctx) -> None:
        target = {"file": c.arg("file")} if c.arg("file") is not None else {"folder": c.arg("folder", "")}
        items = [
            ("Rename", lambda: c.replace("rename", **target), c.f("rename")),
            ("Delete", lambda: c.replace("delete", **target), c.f("delete")),
        ]
        if "file" in target:
            items += [
                ("Move", lambda: c.replace("move", **target), c.f("move")),
                ("Share", lambda: c.replace("share", **target), c.f("share")),
            ]
        c.ui.menu(items)

    @app.screen(
        "rename",
        title="Rename",
        kind="dialog",
        overlay=True,
        funcs=[
            ("name", "New name", "Type the new name"),
            ("ok", "OK", "Rename the file or folder"),
            ("cancel", "Cancel", "Keep the current name"),
        ],
    )
    def rename(c: Ctx) -> None:
        s: S = c.state
        f = find_file(s, c.arg("file"))
        folder = c.arg("folder")
        old = f.name if f is not None else (folder or "").rsplit("/", 1)[-1]

        def ok() -> None:
            name = c.form("name").strip()
            if name == old:
                c.pop()
                return
            parent = f.folder if f is not None else parent_of(folder or "")
            error = name_error(s, parent, name)
            if error:
                c.set_arg("error", error)
                return
            if f is not None:
                f.name = name
                f.modified = c.now()
            elif folder in s.folders:
                move_folder(s, folder, join_path(parent, name))
            c.pop()

        c.ui.dialog(
            "Rename",
            message=c.arg("error", ""),
            fields=[dict(key="name", label="Name", value=old, func=c.f("name"), on_submit=ok)],
            buttons=[("Cancel", c.back(), c.f("cancel")), ("OK", ok, c.f("ok"))],
        )

    @app.screen(
        "delete",
        title="Delete",
        kind="dialog",
        overlay=True,
        funcs=[
            ("confirm", "Delete", "Permanently delete the file or folder"),
            ("cancel", "Cancel", "Keep the file or folder"),
        ],
    )
    def delete(c: Ctx) -> None:
        s: S = c.state
        f = find_file(s, c.arg("file"))
        folder = c.arg("folder")

        def confirm() -> None:
            if f is not None and f in s.files:
                s.files.remove(f)
            elif folder in s.folders:
                inside = folder + "/"
                s.folders = [p for p in s.folders if p != folder and not p.startswith(inside)]
                s.files = [x for x in s.files if x.folder != folder and not x.folder.startswith(inside)]
            c.pop_to("main")

        if f is not None:
            message = f"Delete {f.name}? This can't be undone."
        else:
            n = sum(1 for x in s.files if x.folder == folder or x.folder.startswith(f"{folder}/"))
            message = f"Delete folder {folder} and its {n} file" + ("" if n == 1 else "s") + "?"
        c.ui.dialog(
            "Delete",
            message=message,
            buttons=[("Cancel", c.back(), c.f("cancel")), ("Delete", confirm, c.f("confirm"))],
        )

    @app.screen(
        "move",
        title="Move to folder",
        kind="dialog",
        overlay=True,
        funcs=[
            ("folder", "Destination folder", "Move the file into this folder"),
            ("cancel", "Cancel", "Keep the file where it is"),
        ],
    )
    def move(c: Ctx) -> None:
        s: S = c.state
        f = find_file(s, c.arg("file"))
        targets = ["", *sorted(s.folders, key=str.lower)][:10]

        def pick(dest: str) -> Callable[[], None]:
            def handler() -> None:
                if f is None or dest == f.folder:
                    c.pop()
                    return
                if any(x.folder == dest and x.name == f.name for x in s.files):
                    c.set_arg("error", f"{dest or 'Markor'} already has a file named {f.name}")
                    return
                f.folder = dest
                c.pop()

            return handler

        c.ui.dialog(
            "Move to folder",
            message=c.arg("error", ""),
            items=[(t or "Markor (top folder)", pick(t), c.f("folder")) for t in targets],
            choice=targets.index(f.folder) if f is not None and f.folder in targets else -1,
            buttons=[("Cancel", c.back(), c.f("cancel"))],
        )

    @app.screen(
        "share",
        title="Share",
        kind="dialog",
        overlay=True,
        funcs=[
            ("copy", "Copy to clipboard", "Copy the file's text to the clipboard"),
            ("text", "Share as text", "Send the file's text to another app"),
            ("file", "Share file", "Send the file itself to another app"),
            ("cancel", "Cancel", "Close without sharing"),
        ],
    )
    def share(c: Ctx) -> None:
        s: S = c.state
        f = find_file(s, c.arg("file"))

        def send(copy: bool) -> Callable[[], None]:
            def handler() -> None:
                if f is not None:
                    if copy:
                        c.phone.s.clipboard = f.content
                    else:
                        s.shared.append(f.path)
                c.pop()

            return handler

        c.ui.dialog(
            f"Share {f.name}" if f is not None else "Share",
            items=[
                ("Copy to clipboard", send(True), c.f("copy")),
                ("Share as text", send(False), c.f("text")),
                ("Share file", send(False), c.f("file")),
            ],
            buttons=[("Cancel", c.back(), c.f("cancel"))],
        )

    def choice_dialog(screen: str, title: str, attr: str, options: list[tuple[str, str]], what: str) -> None:
        @app.screen(
            screen,
            title=title,
            kind="dialog",
            overlay=True,
            funcs=[
                ("option", title, f"Choose the {what}"),
                ("cancel", "Cancel", "Close without changing"),
            ],
        )
        def dialog(c: Ctx) -> None:
            s: S = c.state

            def pick(value: str) -> Callable[[], None]:
                def handler() -> None:
                    setattr(s, attr, value)
                    c.pop()

                return handler

            values = [v for v, _ in options]
            current = getattr(s, attr)
            c.ui.dialog(
                title,
                items=[(label, pick(v), c.f("option")) for v, label in options],
                choice=values.index(current) if current in values else -1,
                buttons=[("Cancel", c.back(), c.f("cancel"))],
            )

    choice_dialog("sort", "Sort by", "sort", SORTS, "order files are listed in")
    choice_dialog(
        "default_ext",
        "Default file extension",
        "default_ext",
        [(".md", ".md (Markdown)"), (".txt", ".txt (Plain text)")],
        "extension new files get",
    )
