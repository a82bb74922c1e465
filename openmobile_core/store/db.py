"""The DuckDB connection: migrations, per-thread cursors, transactions and a generic upsert."""

from __future__ import annotations

import contextlib
import json
import re
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import duckdb

from openmobile_core import __version__
from openmobile_core.errors import StoreError
from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.schema import LATEST_VERSION, MIGRATIONS

DB_FILENAME = "openmobile.duckdb"
# Rows per INSERT statement of an upsert: big enough to amortise a statement, small enough to parse fast.
_UPSERT_CHUNK = 256


class Store:
    """One process owns one read-write connection; threads share it through their own cursors.

    ``create=False`` (the read-only commands: status, report, …) refuses a data dir without a database
    instead of creating one. ``blobs`` replaces the blob store (a fault-injecting subclass in the tests).
    """

    def __init__(self, data_dir: Path, *, create: bool = True, blobs: BlobStore | None = None) -> None:
        self.data_dir = Path(data_dir)
        self.path = self.data_dir / DB_FILENAME
        if not create and not self.path.is_file():
            raise StoreError(
                f"no openmobile data in {self.data_dir} ({DB_FILENAME} does not exist); check --data-dir "
                "or data_dir in the config, or create it with `openmobile explore`/`openmobile run`"
            )
        self.data_dir.mkdir(parents=True, exist_ok=True)
        self._conn = _connect(self.path)
        self._local = threading.local()
        self._write_lock = threading.RLock()
        self.blobs = blobs if blobs is not None else BlobStore(self.data_dir / "blobs")
        try:
            self._migrate()
        except BaseException:
            self.close()
            raise

    # connection plumbing ------------------------------------------------------------------------
    def cursor(self) -> duckdb.DuckDBPyConnection:
        cur = getattr(self._local, "cursor", None)
        if cur is None:
            cur = self._conn.cursor()
            self._local.cursor = cur
        return cur

    @contextlib.contextmanager
    def transaction(self) -> Iterator[duckdb.DuckDBPyConnection]:
        """All statements inside commit together or not at all (nesting joins the outer one)."""
        depth = getattr(self._local, "depth", 0)
        cur = self.cursor()
        if depth:
            self._local.depth = depth + 1
            try:
                yield cur
            finally:
                self._local.depth = depth
            return
        # Serialise writers: DuckDB's optimistic concurrency would otherwise abort one of two
        # threads upserting the same row; a lock makes that a wait instead of an error.
        with self._write_lock:
            cur.execute("BEGIN TRANSACTION")
            self._local.depth = 1
            try:
                yield cur
            except BaseException:
                cur.execute("ROLLBACK")
                raise
            else:
                cur.execute("COMMIT")
            finally:
                self._local.depth = 0

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self._conn.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _migrate(self) -> None:
        cur = self.cursor()
        cur.execute(
            "CREATE TABLE IF NOT EXISTS schema_version ("
            "version INTEGER PRIMARY KEY, description VARCHAR, applied_at TIMESTAMP DEFAULT current_timestamp)"
        )
        row = cur.execute("SELECT max(version) FROM schema_version").fetchone()
        current = row[0] or 0
        if current > LATEST_VERSION:
            raise StoreError(
                f"{self.path} has schema version {current}, newer than this code ({LATEST_VERSION}): it was "
                f"written by a newer openmobile-factory (this is {__version__}); upgrade openmobile-factory "
                "to use this data dir. The file was not changed."
            )
        for version, description, statements in MIGRATIONS:
            if version <= current:
                continue
            with self.transaction() as tx:
                for statement in statements:
                    tx.execute(statement)
                tx.execute(
                    "INSERT INTO schema_version (version, description) VALUES (?, ?)", [version, description]
                )

    def schema_version(self) -> int:
        return self.cursor().execute("SELECT max(version) FROM schema_version").fetchone()[0]

    # generic helpers used by the repositories ------------------------------------------------------
    def upsert(
        self,
        table: str,
        rows: Sequence[dict[str, Any]],
        key: Sequence[str] = ("id",),
        *,
        update: bool = True,
        cur: duckdb.DuckDBPyConnection | None = None,
    ) -> int:
        """Insert ``rows``; on a key conflict update the other columns (or keep the old row)."""
        if not rows:
            return 0
        columns = list(rows[0].keys())
        # One statement may not touch the same key twice: keep the last version of each key.
        unique: dict[tuple[Any, ...], dict[str, Any]] = {}
        for row in rows:
            unique[tuple(row[k] for k in key)] = row
        row_marks = "(" + ", ".join("?" for _ in columns) + ")"
        conflict = ", ".join(key)
        others = [c for c in columns if c not in key]
        if update and others:
            action = "DO UPDATE SET " + ", ".join(f"{c} = excluded.{c}" for c in others)
        else:
            action = "DO NOTHING"
        values = [[_encode(row[c]) for c in columns] for row in unique.values()]
        # Many rows per statement: DuckDB's executemany runs one statement per row (~1 ms each, far
        # more on a busy machine), which made a 50-row upsert cost as much as 50 single ones.
        with self.transaction() if cur is None else contextlib.nullcontext(cur) as tx:
            for start in range(0, len(values), _UPSERT_CHUNK):
                chunk = values[start : start + _UPSERT_CHUNK]
                sql = (
                    f"INSERT INTO {table} ({', '.join(columns)}) VALUES {', '.join([row_marks] * len(chunk))} "
                    f"ON CONFLICT ({conflict}) {action}"
                )
                tx.execute(sql, [v for row in chunk for v in row])
        return len(values)

    def count(self, table: str, where: str = "", params: Sequence[Any] = ()) -> int:
        sql = f"SELECT count(*) FROM {table}" + (f" WHERE {where}" if where else "")
        return self.cursor().execute(sql, list(params)).fetchone()[0]

    def table_counts(self, run_id: str | None = None) -> dict[str, int]:
        tables = [
            r[0]
            for r in self.cursor()
            .execute("SELECT table_name FROM information_schema.tables WHERE table_schema = 'main'")
            .fetchall()
        ]
        out = {}
        for table in sorted(tables):
            if table == "schema_version":
                continue
            cols = {
                r[0]
                for r in self.cursor()
                .execute("SELECT column_name FROM information_schema.columns WHERE table_name = ?", [table])
                .fetchall()
            }
            if run_id is not None and "run_id" in cols:
                out[table] = self.count(table, "run_id = ?", [run_id])
            elif run_id is not None and table == "runs":
                out[table] = self.count(table, "id = ?", [run_id])
            else:
                out[table] = self.count(table)
        return out


_LOCK_HOLDER = re.compile(r"Conflicting lock is held in (?P<program>.*?) \(PID (?P<pid>\d+)\)")


def _connect(path: Path) -> duckdb.DuckDBPyConnection:
    """The read-write connection, or a ``StoreError`` that says why not: which process holds the file
    (DuckDB's lock error names its PID), or that the file is not a DuckDB database."""
    try:
        return duckdb.connect(str(path))
    except duckdb.Error as exc:
        text = str(exc)
        holder = _LOCK_HOLDER.search(text)
        if holder is not None:
            raise StoreError(
                f"{path} is in use by pid {holder['pid']} ({holder['program']}): DuckDB allows one read-write "
                "process per file. Wait for that process to finish (or stop it), or use another --data-dir.",
                transient=True,
            ) from None
        if "lock" in text.lower():
            raise StoreError(
                f"{path} is in use by another process ({text}): DuckDB allows one read-write process per file",
                transient=True,
            ) from None
        raise StoreError(f"cannot open {path}: {text}") from None


def _encode(value: Any) -> Any:
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True, ensure_ascii=False)
    return value
