"""Offline task recipes for Markor: notes and folders created, edited, moved and deleted, settings, lookups."""

from __future__ import annotations

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, q, recipe
from openmobile_core.sim.apps.markor.state import files_in, join_path

_NEW_NOTES = [
    ("packing_list.md", "Passport, charger, sunscreen"),
    ("meeting_notes.md", "Decide the launch date"),
    ("gift_ideas.md", "Headphones for Alex"),
    ("book_quotes.md", "So it goes"),
    ("weekly_goals.md", "Run three times"),
]
_LINES = ["Follow up on Friday", "Buy more coffee", "Call the bank", "Review chapter 3"]


def _files(c: RecipeCtx) -> list:
    return list(c.state.files)


@recipe("markor.create_note", "new file", "create", "note", "document", "add")
def create_note(c: RecipeCtx) -> Draft | None:
    folder = c.pick(["", *c.state.folders[:4]])
    taken = {f.name for f in files_in(c.state, folder)}
    free = [n for n in _NEW_NOTES if n[0] not in taken]
    name, text = c.pick(free)
    path = join_path(folder, name)
    where = f"in the {q(folder)} folder" if folder else "at the top level"
    return Draft(
        f"Create a note {q(name)} {where} in Markor containing the line {q(text)}.",
        "Markor creates files in the open folder and edits them.",
        (("file_exists", (path,)), ("file_contains", (path, text))),
    )


@recipe("markor.delete", "delete", "remove", "file")
def delete(c: RecipeCtx) -> Draft | None:
    f = c.pick(_files(c))
    return Draft(
        f"Delete the file {q(f.path)} from Markor.",
        f"{f.path} is in the file browser.",
        (("file_absent", (f.path,)),),
    )


@recipe("markor.rename", "rename", "file", "name")
def rename(c: RecipeCtx) -> Draft | None:
    f = c.pick(_files(c))
    stem, dot, ext = f.name.rpartition(".")
    new = f"{stem or ext} {c.pick(['2026', 'old', 'final', 'v2'])}{dot}{ext if stem else ''}"
    if any(g.folder == f.folder and g.name == new for g in c.state.files):
        return None
    path = join_path(f.folder, new)
    return Draft(
        f"Rename the Markor file {q(f.path)} to {q(new)}, keeping it in the same folder.",
        "Files can be renamed from their menu.",
        (("file_exists", (path,)), ("file_absent", (f.path,))),
    )


@recipe("markor.append", "edit", "text", "content", "document", "file")
def append(c: RecipeCtx) -> Draft | None:
    f = c.pick(_files(c))
    line = c.fresh(_LINES, [ln for ln in f.content.splitlines()])
    if line is None:
        return None
    return Draft(
        f"Open {q(f.path)} in Markor and add the line {q(line)} at the end.",
        "Files open in the editor.",
        (("file_contains", (f.path, line)),),
    )


@recipe("markor.move", "move", "folder", "file")
def move(c: RecipeCtx) -> Draft | None:
    f = c.pick(_files(c))
    targets = [
        d
        for d in c.state.folders
        if d != f.folder and not any(g.name == f.name and g.folder == d for g in c.state.files)
    ]
    if not targets:
        return None
    folder = c.pick(targets)
    return Draft(
        f"Move {q(f.path)} into the {q(folder)} folder.",
        "Files can be moved between folders.",
        (("file_in_folder", (f.name, folder)), ("file_absent", (f.path,))),
    )


@recipe("markor.delete_folder", "folder", "delete", "remove")
def delete_folder(c: RecipeCtx) -> Draft | None:
    empty_first = sorted(c.state.folders, key=lambda d: len(files_in(c.state, d)))
    if not empty_first:
        return None
    folder = c.pick(empty_first[:3])
    return Draft(
        f"Delete the {q(folder)} folder in Markor along with all the files in it.",
        f"{folder} is a folder in the file browser.",
        (("folder_absent", (folder,)),),
    )


@recipe("markor.preferences", "settings", "line numbers", "extension", "auto-save")
def preferences(c: RecipeCtx) -> Draft | None:
    ext = ".txt" if c.state.default_ext == ".md" else ".md"
    return Draft(
        f"In Markor's settings, {'show' if not c.state.line_numbers else 'hide'} line numbers and make {q(ext)} "
        "the default extension for new files.",
        "Markor settings hold both options.",
        (("line_numbers_is", (not c.state.line_numbers,)), ("default_ext_is", (ext,))),
    )


@recipe("markor.ask_count", "folder", "files", "count", "browse")
def ask_count(c: RecipeCtx) -> Draft | None:
    folder = c.pick(c.state.folders)
    n = len(files_in(c.state, folder))
    return Draft(
        f"How many files are directly inside the {q(folder)} folder in Markor? Answer with a single number.",
        "The file browser lists each folder's files.",
        (),
        str(n),
    )


@recipe("markor.ask_first_line", "document", "view", "content", "read")
def ask_first_line(c: RecipeCtx) -> Draft | None:
    f = c.maybe_pick([f for f in _files(c) if f.content.strip()])
    if f is None:
        return None
    first = next(ln for ln in f.content.splitlines() if ln.strip()).strip()
    return Draft(
        f"What does the first line of {q(f.path)} say? Answer with the line's text only.",
        "Opening a file shows its text.",
        (),
        first,
    )


RECIPES = (
    create_note,
    delete,
    rename,
    append,
    move,
    delete_folder,
    preferences,
    ask_count,
    ask_first_line,
)
