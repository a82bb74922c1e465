"""Markor's typed state (files in a folder tree) and the pure helpers its screens and checkers share."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime

from openmobile_core.sim import theme as T

EXTS = (".md", ".txt")
SORTS = [
    ("name", "Name (A-Z)"),
    ("name_desc", "Name (Z-A)"),
    ("date", "Date modified (newest first)"),
    ("date_asc", "Date modified (oldest first)"),
]


@dataclass
class MdFile:
    id: int
    folder: str  # "" is the top folder; nested folders use "/" ("Work/Meetings")
    name: str  # with its extension
    content: str
    modified: datetime

    @property
    def path(self) -> str:
        return join_path(self.folder, self.name)


@dataclass
class MarkorState:
    folders: list[str]
    files: list[MdFile]
    next_id: int
    sort: str = "name"
    line_numbers: bool = False
    auto_save: bool = True
    open_in_view: bool = False
    default_ext: str = ".md"
    shared: list[str] = field(default_factory=list)


def join_path(folder: str, name: str) -> str:
    return f"{folder}/{name}" if folder else name


def parent_of(folder: str) -> str:
    return folder.rsplit("/", 1)[0] if "/" in folder else ""


def find_file(s: MarkorState, file_id: int | None) -> MdFile | None:
    return next((f for f in s.files if f.id == file_id), None)


def file_at(s: MarkorState, path: str) -> MdFile | None:
    path = path.strip("/")
    return next((f for f in s.files if f.path == path), None)


def subfolders(s: MarkorState, folder: str) -> list[str]:
    return sorted((p for p in s.folders if parent_of(p) == folder), key=str.lower)


def files_in(s: MarkorState, folder: str) -> list[MdFile]:
    files = [f for f in s.files if f.folder == folder]
    if s.sort.startswith("date"):
        return sorted(files, key=lambda f: (f.modified, f.name.lower()), reverse=s.sort == "date")
    return sorted(files, key=lambda f: f.name.lower(), reverse=s.sort == "name_desc")


def search_files(s: MarkorState, query: str) -> list[MdFile]:
    q = query.strip().lower()
    if not q:
        return []
    return sorted((f for f in s.files if q in f.name.lower()), key=lambda f: (f.name.lower(), f.folder))


def name_error(s: MarkorState, folder: str, name: str) -> str:
    if not name or name in (".", ".."):
        return "Enter a name"
    if "/" in name:
        return "A name can't contain /"
    if join_path(folder, name) in s.folders or any(f.folder == folder and f.name == name for f in s.files):
        return f"{name} already exists"
    return ""


def move_folder(s: MarkorState, old: str, new: str) -> None:
    def moved(p: str) -> str:
        return new + p[len(old) :] if p == old or p.startswith(old + "/") else p

    s.folders = [moved(p) for p in s.folders]
    for f in s.files:
        f.folder = moved(f.folder)


def size_label(content: str) -> str:
    n = len(content.encode())
    return f"{n} B" if n < 1024 else f"{n / 1024:.1f} KB"


def when_label(dt: datetime) -> str:
    return f"{dt.strftime('%b')} {dt.day}, {dt.year}  {dt.hour:02d}:{dt.minute:02d}"


def render_markdown(content: str) -> list[tuple[str, int, bool, tuple[int, int, int]]]:
    """(text, size, bold, colour) per displayed line: headings, bullets, checkboxes, quotes, rules."""
    out: list[tuple[str, int, bool, tuple[int, int, int]]] = []
    width = T.WIDTH - 2 * T.MARGIN
    for raw in content.split("\n"):
        line = raw.strip()
        size, bold, color = T.BODY, False, T.TEXT
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            line = line.lstrip("#").strip()
            size, bold = {1: T.TITLE + 8, 2: T.TITLE - 4}.get(level, T.BODY + 2), True
        elif line.startswith(("- [ ] ", "- [x] ")):
            line = ("[x] " if line[3] == "x" else "[  ] ") + line[6:]
        elif line.startswith(("- ", "* ")):
            line = "·  " + line[2:]
        elif line.startswith(">"):
            line, color = line.lstrip("> "), T.TEXT2
        elif line.startswith("|"):
            if set(line) <= set("|- "):
                continue
            line = "   ".join(cell.strip() for cell in line.strip("|").split("|"))
        elif line in ("---", "***"):
            out.append(("---", size, False, color))
            continue
        if line.startswith("**") and line.count("**") == 2 and line.endswith("**"):
            bold = True
        line = line.replace("**", "").replace("`", "")
        if line.startswith("*") and line.endswith("*") and len(line) > 1:
            line, color = line.strip("*"), T.TEXT2
        if not line:
            out.append(("", size, False, color))
            continue
        out.extend((part, size, bold, color) for part in T.wrap(line, size, width))
    return out
