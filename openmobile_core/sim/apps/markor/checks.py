"""Markor's checkers: pure predicates over ``MarkorState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.apps.markor.state import file_at, files_in

CHECKERS: dict[str, Callable[..., bool]] = {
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
