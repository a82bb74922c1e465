"""Forward-only schema migrations, one ``migrations/NNNN_<name>.sql`` file each, applied once and
recorded in ``schema_version``.

A file's first line is a ``-- description`` comment; its statements are separated by ``;`` at the end
of a line. Never edit a released file: add the next number.
"""

from __future__ import annotations

import re
from importlib import resources
from importlib.resources.abc import Traversable

_NAME = re.compile(r"^(\d{4})_[a-z0-9_]+\.sql$")


def _statements(sql: str) -> list[str]:
    """The file's statements, without comment lines (DDL here holds no ``;`` inside a literal)."""
    body = "\n".join(line for line in sql.splitlines() if not line.lstrip().startswith("--"))
    return [s.strip() for s in re.split(r";\s*$", body, flags=re.M) if s.strip()]


def load_migrations(folder: Traversable) -> list[tuple[int, str, list[str]]]:
    """Every ``NNNN_<name>.sql`` in ``folder``, in order; ``ValueError`` for a missing description or a
    gap in the numbers."""
    found = []
    for entry in folder.iterdir():
        match = _NAME.match(entry.name)
        if match is None:
            continue
        sql = entry.read_text(encoding="utf-8")
        first = sql.splitlines()[0] if sql else ""
        if not first.startswith("-- "):
            raise ValueError(f"migration {entry.name} must start with a '-- description' line")
        found.append((int(match.group(1)), first[3:].strip(), _statements(sql)))
    found.sort()
    versions = [v for v, _, _ in found]
    if versions != list(range(1, len(found) + 1)):
        raise ValueError(f"migrations must be numbered 1..N without gaps; found {versions}")
    return found


# (version, description, statements), in order.
MIGRATIONS: list[tuple[int, str, list[str]]] = load_migrations(resources.files(__package__) / "migrations")

LATEST_VERSION = MIGRATIONS[-1][0]
