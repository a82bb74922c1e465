"""Markor's dialogs and context menu: create file or folder, rename, delete, move and share."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.markor.state import (
    EXTS,
    MarkorState,
    MdFile,
    find_file,
    join_path,
    move_folder,
    name_error,
    parent_of,
)
from openmobile_core.sim.patterns import confirm_dialog, text_dialog


def new_file(app: App) -> None:
    """The new-file dialog: file type and name; OK opens the editor."""

    @app.screen("new_file")
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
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


def _create_folder(c: Ctx, text: str) -> bool:
    s: MarkorState = c.state
    folder, name = c.arg("folder", ""), text.strip()
    error = name_error(s, folder, name)
    if error:
        c.set_arg("error", error)
        return False
    s.folders.append(join_path(folder, name))
    return True


def new_folder(app: App) -> None:
    """The new-folder dialog."""
    text_dialog(
        app,
        "new_folder",
        field="name",
        ok_id="create",
        message=lambda c: c.arg("error", ""),
        on_ok=_create_folder,
    )


def file_menu(app: App) -> None:
    """The long-press menu of a file (rename, delete, move, share) or a folder."""

    @app.screen("file_menu")
    def build(c: Ctx) -> None:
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


def _old_name(c: Ctx) -> str:
    f = find_file(c.state, c.arg("file"))
    return f.name if f is not None else (c.arg("folder") or "").rsplit("/", 1)[-1]


def _rename(c: Ctx, text: str) -> bool:
    s: MarkorState = c.state
    f = find_file(s, c.arg("file"))
    folder = c.arg("folder")
    name = text.strip()
    if name == _old_name(c):
        return True
    parent = f.folder if f is not None else parent_of(folder or "")
    error = name_error(s, parent, name)
    if error:
        c.set_arg("error", error)
        return False
    if f is not None:
        f.name = name
        f.modified = c.now()
    elif folder in s.folders:
        move_folder(s, folder, join_path(parent, name))
    return True


def rename(app: App) -> None:
    """The rename dialog for a file or a folder, prefilled with its name."""
    text_dialog(
        app,
        "rename",
        field="name",
        label="Name",
        message=lambda c: c.arg("error", ""),
        value=_old_name,
        on_ok=_rename,
    )


def _doomed(c: Ctx) -> str:
    s: MarkorState = c.state
    f = find_file(s, c.arg("file"))
    if f is not None:
        return f"Delete {f.name}? This can't be undone."
    folder = c.arg("folder")
    n = sum(1 for x in s.files if x.folder == folder or x.folder.startswith(f"{folder}/"))
    return f"Delete folder {folder} and its {n} file" + ("" if n == 1 else "s") + "?"


def _delete(c: Ctx) -> None:
    s: MarkorState = c.state
    f = find_file(s, c.arg("file"))
    folder = c.arg("folder")
    if f is not None and f in s.files:
        s.files.remove(f)
    elif folder in s.folders:
        inside = folder + "/"
        s.folders = [p for p in s.folders if p != folder and not p.startswith(inside)]
        s.files = [x for x in s.files if x.folder != folder and not x.folder.startswith(inside)]
    c.pop_to("main")


def delete(app: App) -> None:
    """The confirmation before deleting a file, or a folder with its files."""
    confirm_dialog(
        app, "delete", confirm_id="confirm", heading="Delete", message=_doomed, on_confirm=_delete, pops=0
    )


def move(app: App) -> None:
    """The destination folders a file can move to."""

    @app.screen("move")
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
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


def share(app: App) -> None:
    """The share dialog: copy the text, or share it or the file."""

    @app.screen("share")
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
        f = find_file(s, c.arg("file"))

        def send(copy: bool) -> Callable[[], None]:
            def handler() -> None:
                if f is not None:
                    if copy:
                        c.phone.set_clipboard(f.content)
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
