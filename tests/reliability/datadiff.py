"""Diff two data dirs table by table and blob by blob: the reliability suite's one notion of "the same data"."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from openmobile_core.store.db import Store
from openmobile_core.store.dump import VOLATILE, dump


@dataclass(frozen=True)
class DataDiff:
    """What differs between data dir ``a`` (the reference, a clean run) and ``b``."""

    tables: dict[str, tuple[list[tuple], list[tuple]]] = field(default_factory=dict)  # only in a, only in b
    blobs_only_in_a: frozenset[str] = frozenset()
    blobs_only_in_b: frozenset[str] = frozenset()  # orphans or extra blobs of the faulty run
    duplicates_in_b: dict[str, int] = field(default_factory=dict)  # table -> duplicated rows

    @property
    def empty(self) -> bool:
        return not (self.tables or self.blobs_only_in_a or self.blobs_only_in_b or self.duplicates_in_b)

    def __str__(self) -> str:
        if self.empty:
            return "no difference"
        lines = []
        for table, (only_a, only_b) in sorted(self.tables.items()):
            lines.append(
                f"{table}: {len(only_a)} rows only in the reference, {len(only_b)} only in the other"
            )
            lines += [f"  - {row!r:.300}" for row in only_a[:3]]
            lines += [f"  + {row!r:.300}" for row in only_b[:3]]
        for table, n in sorted(self.duplicates_in_b.items()):
            lines.append(f"{table}: {n} duplicated rows")
        if self.blobs_only_in_a:
            lines.append(f"blobs only in the reference: {sorted(self.blobs_only_in_a)[:5]}")
        if self.blobs_only_in_b:
            lines.append(f"blobs only in the other: {sorted(self.blobs_only_in_b)[:5]}")
        return "\n".join(lines)


def blob_names(data_dir: Path) -> frozenset[str]:
    root = Path(data_dir) / "blobs"
    return frozenset(p.name for p in root.rglob("*") if p.is_file() and not p.name.startswith(".tmp-"))


def diff_data_dirs(a: Path, b: Path, volatile=VOLATILE, tables: set[str] | None = None) -> DataDiff:
    """Compare every table (or ``tables``) of two data dirs over their non-volatile columns."""
    with Store(Path(a)) as sa, Store(Path(b)) as sb:
        rows_a, rows_b = dump(sa, volatile), dump(sb, volatile)
    differing, duplicates = {}, {}
    for table in sorted(set(rows_a) | set(rows_b)):
        if tables is not None and table not in tables:
            continue
        ca, cb = Counter(rows_a.get(table, [])), Counter(rows_b.get(table, []))
        extra = sum(n - 1 for n in cb.values() if n > 1)
        if extra:
            duplicates[table] = extra
        if ca != cb:
            differing[table] = (
                sorted((ca - cb).elements(), key=repr),
                sorted((cb - ca).elements(), key=repr),
            )
    ba, bb = blob_names(a), blob_names(b)
    return DataDiff(differing, ba - bb, bb - ba, duplicates)
