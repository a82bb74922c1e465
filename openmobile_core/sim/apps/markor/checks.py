"""Markor's checker vocabulary: pure predicates over ``MarkorState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from openmobile_core.sim.apps.markor.state import EXTS, SORTS, file_at, files_in
from openmobile_core.sim.vocab import C, EntityKind, P, makes, spec, uses

ENTITIES = (
    EntityKind("file", "files (path, e.g. 'Work/notes.md')", lambda s: [(f.path,) for f in s.files]),
    EntityKind("folder", "folders (path)", lambda s: [(p,) for p in s.folders]),
)

_FILE = uses("file", "path")

CHECKERS = (
    spec(
        "file_exists",
        "a file exists at path",
        lambda s, path: file_at(s, path) is not None,
        P("path"),
        entity=makes("file", "path"),
    ),
    spec("file_absent", "no file at path", lambda s, path: file_at(s, path) is None, P("path"), entity=_FILE),
    spec(
        "folder_exists",
        "a folder exists at path",
        lambda s, path: path.strip("/") in s.folders,
        P("path"),
        entity=makes("folder", "path"),
    ),
    spec(
        "folder_absent",
        "no folder at path",
        lambda s, path: path.strip("/") not in s.folders,
        P("path"),
        entity=uses("folder", "path"),
    ),
    spec(
        "file_contains",
        "the file at path contains text (case-sensitive)",
        lambda s, path, text: (f := file_at(s, path)) is not None and text in f.content,
        P("path"),
        P("text"),
        entity=_FILE,
    ),
    spec(
        "file_content_is",
        "the file's whole content is text (ends trimmed)",
        lambda s, path, text: (f := file_at(s, path)) is not None and f.content.strip() == text.strip(),
        P("path"),
        P("text"),
        entity=_FILE,
    ),
    spec(
        "file_in_folder",
        "a file named name (with extension) is in folder ('' = top)",
        lambda s, name, folder: any(f.name == name and f.folder == folder.strip("/") for f in s.files),
        P("name"),
        P("folder"),
    ),
    spec(
        "file_count_in",
        "folder holds exactly n files",
        lambda s, folder, n: len(files_in(s, folder.strip("/"))) == n,
        P("folder"),
        P("n", "int"),
    ),
    spec(
        "line_numbers_is",
        "line numbers are shown or not",
        lambda s, on: s.line_numbers == on,
        P("on", "bool"),
    ),
    spec("auto_save_is", "auto-save is on or off", lambda s, on: s.auto_save == on, P("on", "bool")),
    spec(
        "default_ext_is", "new files get extension ext", lambda s, ext: s.default_ext == ext, C("ext", EXTS)
    ),
    spec(
        "sort_is",
        "files are sorted by order",
        lambda s, order: s.sort == order,
        C("order", [code for code, _ in SORTS]),
    ),
)
