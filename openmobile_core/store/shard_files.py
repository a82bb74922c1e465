"""Shard files: a device shard's rows as Parquet plus the blobs they reference, under a folder of shared
storage with a manifest written last, and their idempotent ingest into a store (``shard_outputs``).

A folder (``<run>/<shard_id>/<attempt>/`` for outputs, ``…/input/`` for what the shard reads) holds
``tables/<table>.parquet``, ``blobs/<sha256>.<ext>`` and ``manifest.json``. The manifest lists every
file with its row count and hash, so a folder without one is incomplete and is refused, and a file
that does not match it (truncated, or a blob whose bytes do not hash to its name) refuses the whole
ingest before any row is written. Rows go in with ``INSERT OR REPLACE … BY NAME`` (ids are stable,
so a row from another host is the row this host would have written; a row the shard changed, such as
a blacklist hit count or a rewritten step, replaces the old one) in one transaction with the mark of
the manifest: a manifest ingested once is skipped, and a re-ingest adds nothing.
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from openmobile_core.errors import BlobCorruptError, BlobNotFoundError, StoreError
from openmobile_core.store.db import Store
from openmobile_core.store.schema import LATEST_VERSION
from openmobile_core.store.shared import SharedStorage

FORMAT = 1
MANIFEST = "manifest.json"
INPUT = "input"
ShardStatus = Literal["done", "failed"]

# Columns that name a blob, and the blob's extension.
BLOB_COLUMNS: dict[str, tuple[tuple[str, str], ...]] = {
    "observations": (("screenshot_sha", "png"),),
    "trajectories": (("final_screenshot_sha", "png"),),
    "steps": (("screenshot_sha", "png"), ("hierarchy_sha", "xml")),
}
# What a device stage writes (every row of these tables in its scratch store goes back) …
OUTPUT_TABLES: dict[str, tuple[str, ...]] = {
    "explore": ("sessions", "observations", "transitions", "blacklist", "llm_calls"),
    "rollout": ("trajectories", "steps", "llm_calls"),
}
# … and what it reads (see ``explore_inputs`` / ``rollout_inputs``).
INPUT_TABLES: dict[str, tuple[str, ...]] = {
    "explore": ("sessions", "observations", "transitions", "blacklist", "llm_calls"),
    "rollout": ("tasks", "trajectories", "steps", "llm_calls"),
}
# Ingest order: a table before the tables that reference it (DuckDB declares no foreign keys, but a
# reader of a half-done ingest never exists either: it is one transaction).
ORDER = (
    "tasks",
    "sessions",
    "observations",
    "transitions",
    "blacklist",
    "trajectories",
    "steps",
    "llm_calls",
)
# child table → (its reference column, the parent table): shard files hold every child row of each
# parent row they hold, so an ingest drops the store's other children of those parents (a replayed
# episode with fewer steps leaves none of the old ones behind, as ``TrajectoryRepo.replace`` does).
WHOLE_CHILDREN: dict[str, tuple[str, str]] = {"steps": ("trajectory_id", "trajectories")}


def stage_family(stage: str) -> str:
    """``explore`` or ``rollout`` for a stage key (``rollout.error_intervention`` → ``rollout``)."""
    family = stage.split(".", 1)[0]
    if family not in OUTPUT_TABLES:
        raise StoreError(f"stage {stage!r} has no shard files (device stages: {', '.join(OUTPUT_TABLES)})")
    return family


def shard_folder(run_id: str, shard_id: str, attempt: int) -> str:
    """Where one attempt of a shard leaves its files, relative to the shared root."""
    return f"{run_id}/{shard_id}/{attempt:04d}"


@dataclass(frozen=True, slots=True)
class Selection:
    """The rows of ``table`` matching ``where`` (SQL over that table's columns, ``?`` parameters)."""

    table: str
    where: str = ""
    params: tuple[Any, ...] = ()


def explore_inputs(run_id: str, app: str, shard_id: str) -> list[Selection]:
    """What an exploration shard reads: the app's stored sessions (done ones are skipped, their steps
    rebuild the walk's ledger), the blacklist whose hits it adds to, and the shard's model calls (the
    response cache of a retried attempt)."""
    per_app = Selection("sessions", "run_id = ? AND app = ?", (run_id, app))
    return [
        per_app,
        Selection("observations", "run_id = ? AND app = ?", (run_id, app)),
        Selection("transitions", "run_id = ? AND app = ?", (run_id, app)),
        Selection("blacklist", "run_id = ? AND app = ?", (run_id, app)),
        Selection("llm_calls", "shard_id = ?", (shard_id,)),
    ]


def rollout_inputs(
    run_id: str, task_ids: Sequence[str], strategy: str, round: int, shard_id: str
) -> list[Selection]:
    """What a rollout shard reads: its task rows, the trajectories (and their steps) of those tasks
    under its strategy and round (done ones are skipped; their sample steps may still need their
    rewrite), and the shard's model calls."""
    ids = (list(task_ids),)
    trajectories = "run_id = ? AND task_id IN (SELECT unnest(?::VARCHAR[])) AND strategy = ? AND round = ?"
    return [
        Selection("tasks", "run_id = ? AND id IN (SELECT unnest(?::VARCHAR[]))", (run_id, *ids)),
        Selection("trajectories", trajectories, (run_id, *ids, strategy, round)),
        Selection(
            "steps",
            f"trajectory_id IN (SELECT id FROM trajectories WHERE {trajectories})",
            (run_id, *ids, strategy, round),
        ),
        Selection("llm_calls", "shard_id = ?", (shard_id,)),
    ]


def all_rows(tables: Iterable[str]) -> list[Selection]:
    return [Selection(t) for t in tables]


@dataclass(frozen=True, slots=True)
class TableFile:
    file: str  # relative to the folder
    rows: int
    sha256: str


@dataclass(frozen=True, slots=True)
class Manifest:
    run_id: str
    stage: str
    shard_id: str
    shard: str  # the shard's name: its app, or app:slice
    attempt: int
    host: str
    kind: Literal["input", "output"]
    status: ShardStatus
    tables: dict[str, TableFile]
    blobs: dict[str, str]  # sha256 → extension, the blobs shipped in the folder
    error: dict[str, Any] | None = None  # {type, message, transient} of a failed shard
    flow_run_id: str | None = None
    schema_version: int = LATEST_VERSION
    format: int = FORMAT

    def to_json(self) -> bytes:
        return json.dumps(asdict(self), sort_keys=True, indent=1).encode()

    @classmethod
    def from_json(cls, data: bytes, where: str) -> Manifest:
        try:
            raw = json.loads(data)
            tables = {name: TableFile(**t) for name, t in raw.pop("tables").items()}
            return cls(tables=tables, **raw)
        except (ValueError, TypeError, KeyError, AttributeError) as exc:
            raise StoreError(f"{where} is not a shard manifest: {exc}") from None

    @property
    def rows(self) -> dict[str, int]:
        return {name: t.rows for name, t in self.tables.items()}


def _blob_refs(cur: Any, table: str, source: str, params: Sequence[Any] = ()) -> set[tuple[str, str]]:
    """(sha, ext) of every blob the rows of ``source`` (a table or ``read_parquet(…)``) name."""
    refs: set[tuple[str, str]] = set()
    for column, ext in BLOB_COLUMNS.get(table, ()):
        sql = f"SELECT DISTINCT {column} FROM {source} WHERE {column} IS NOT NULL"
        refs.update((r[0], ext) for r in cur.execute(sql, list(params)).fetchall())
    return refs


def write_shard_files(
    store: Store,
    storage: SharedStorage,
    folder: str,
    selections: Sequence[Selection],
    manifest: Manifest,
    *,
    skip_blobs: Iterable[str] = (),
) -> Manifest:
    """Write the selected rows of ``store`` (``manifest.tables`` and ``.blobs`` are filled in here)
    and the blobs they reference, except ``skip_blobs`` (ones the reader already holds), under
    ``folder``; the manifest goes last. Returns the manifest written. ``BlobNotFoundError`` when a
    row names a blob the store lacks (nothing would make the files whole)."""
    skip = set(skip_blobs)
    tables: dict[str, TableFile] = {}
    blobs: dict[str, str] = {}
    cur = store.cursor()
    with tempfile.TemporaryDirectory(prefix="openmobile-shard-") as tmp:
        for sel in selections:
            where = f" WHERE {sel.where}" if sel.where else ""
            query = f"SELECT * FROM {sel.table}{where} ORDER BY ALL"
            local = Path(tmp) / f"{sel.table}.parquet"
            cur.execute(f"COPY ({query}) TO {_literal(local)} (FORMAT parquet)", list(sel.params))
            rows = cur.execute(f"SELECT count(*) FROM ({query})", list(sel.params)).fetchone()[0]
            data = local.read_bytes()
            rel = f"tables/{sel.table}.parquet"
            storage.put_bytes(f"{folder}/{rel}", data)
            tables[sel.table] = TableFile(rel, int(rows), hashlib.sha256(data).hexdigest())
            for sha, ext in _blob_refs(cur, sel.table, f"({query})", sel.params):
                if sha in skip or sha in blobs:
                    continue
                storage.put_bytes(f"{folder}/blobs/{sha}.{ext}", store.blobs.get(sha, ext))
                blobs[sha] = ext
    done = Manifest(**{**asdict(manifest), "tables": tables, "blobs": blobs})
    storage.put_bytes(f"{folder}/{MANIFEST}", done.to_json())
    return done


def read_manifest(storage: SharedStorage, folder: str) -> tuple[Manifest, str]:
    """The folder's manifest and its sha256; ``StoreError`` when it has none (incomplete)."""
    rel = f"{folder}/{MANIFEST}"
    if not storage.exists(rel):
        raise StoreError(
            f"shard files at {storage.url_of(folder)} have no {MANIFEST}: they are incomplete (the shard's "
            "flow run did not finish writing them) and are not ingested"
        )
    data = storage.read_bytes(rel)
    return Manifest.from_json(data, storage.url_of(rel)), hashlib.sha256(data).hexdigest()


@dataclass(frozen=True, slots=True)
class IngestResult:
    manifest: Manifest
    manifest_sha: str
    already: bool  # ingested before: nothing was read or written
    added: dict[str, int] = field(default_factory=dict)  # new rows per table
    blobs_added: int = 0

    @property
    def rows_added(self) -> int:
        return sum(self.added.values())


def ingest_shard_files(
    store: Store,
    storage: SharedStorage,
    folder: str,
    *,
    allowed: Sequence[str],
    mark: bool = True,
) -> IngestResult:
    """Ingest the files under ``folder`` into ``store``: check the manifest (present, this schema,
    only ``allowed`` tables), the files against it and the blobs against their names, copy the blobs
    ``store`` lacks, then insert every table and (``mark``) record the manifest in ``shard_outputs``,
    in one transaction. A manifest recorded before is skipped. Refusals are ``StoreError``s
    (``BlobCorruptError``, ``BlobNotFoundError``) raised before any row is written."""
    manifest, digest = read_manifest(storage, folder)
    where = storage.url_of(folder)
    if mark and store.count("shard_outputs", "manifest_sha = ?", [digest]):
        return IngestResult(manifest, digest, already=True)
    if manifest.format != FORMAT or manifest.schema_version != store.schema_version():
        raise StoreError(
            f"shard files at {where} are format {manifest.format}, schema {manifest.schema_version}; this "
            f"store reads format {FORMAT}, schema {store.schema_version()} (run the same version on every host)"
        )
    unknown = sorted(set(manifest.tables) - set(allowed))
    if unknown:
        raise StoreError(
            f"shard files at {where} hold table(s) {', '.join(unknown)}, which {manifest.stage} shards do not "
            f"write (they write {', '.join(allowed)})"
        )
    with tempfile.TemporaryDirectory(prefix="openmobile-ingest-") as tmp:
        files = _fetch_tables(storage, folder, manifest, Path(tmp))
        cur = store.cursor()
        for table, path in files.items():
            rows = cur.execute("SELECT count(*) FROM read_parquet(?)", [str(path)]).fetchone()[0]
            if rows != manifest.tables[table].rows:
                raise StoreError(
                    f"{where}: {table} has {rows} rows, its manifest says {manifest.tables[table].rows}"
                )
        blobs_added = _copy_blobs(store, storage, folder, manifest)
        _check_blob_refs(store, files, where)
        added: dict[str, int] = {}
        with store.transaction() as tx:
            # Checked again under the write lock: two threads ingesting one folder add it once.
            if (
                mark
                and tx.execute(
                    "SELECT count(*) FROM shard_outputs WHERE manifest_sha = ?", [digest]
                ).fetchone()[0]
            ):
                return IngestResult(manifest, digest, already=True)
            for table in sorted(files, key=_rank):
                source = _parquet(files[table])
                before = tx.execute(f"SELECT count(*) FROM {table}").fetchone()[0]
                child = WHOLE_CHILDREN.get(table)
                if child is not None and child[1] in files:
                    key, parent = child
                    tx.execute(
                        f"DELETE FROM {table} WHERE {key} IN (SELECT id FROM {_parquet(files[parent])}) "
                        f"AND id NOT IN (SELECT id FROM {source})"
                    )
                tx.execute(f"INSERT OR REPLACE INTO {table} BY NAME SELECT * FROM {source}")
                added[table] = tx.execute(f"SELECT count(*) FROM {table}").fetchone()[0] - before
            if mark:
                tx.execute(
                    "INSERT INTO shard_outputs (manifest_sha, shard_id, run_id, stage, attempt, status, host, "
                    "flow_run_id, manifest_url, row_counts, rows_added, blobs, blobs_added) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    [
                        digest,
                        manifest.shard_id,
                        manifest.run_id,
                        manifest.stage,
                        manifest.attempt,
                        manifest.status,
                        manifest.host,
                        manifest.flow_run_id,
                        storage.url_of(f"{folder}/{MANIFEST}"),
                        json.dumps(manifest.rows, sort_keys=True),
                        json.dumps(added, sort_keys=True),
                        len(manifest.blobs),
                        blobs_added,
                    ],
                )
    return IngestResult(manifest, digest, already=False, added=added, blobs_added=blobs_added)


def _literal(path: Path) -> str:
    return "'" + str(path).replace("'", "''") + "'"


def _parquet(path: Path) -> str:
    return f"read_parquet({_literal(path)})"


def _rank(table: str) -> int:
    return ORDER.index(table) if table in ORDER else len(ORDER)


def _fetch_tables(storage: SharedStorage, folder: str, manifest: Manifest, tmp: Path) -> dict[str, Path]:
    """Download every table file, checked against the manifest's hash."""
    files: dict[str, Path] = {}
    for table, entry in manifest.tables.items():
        data = storage.read_bytes(f"{folder}/{entry.file}")
        if hashlib.sha256(data).hexdigest() != entry.sha256:
            raise StoreError(
                f"{storage.url_of(folder)}/{entry.file} does not match its manifest (changed or truncated)"
            )
        path = tmp / f"{table}.parquet"
        path.write_bytes(data)
        files[table] = path
    return files


def _copy_blobs(store: Store, storage: SharedStorage, folder: str, manifest: Manifest) -> int:
    """Copy the shipped blobs ``store`` lacks, each verified against its name first; returns how many
    were copied. A blob whose bytes do not hash to its name is refused (``BlobCorruptError``); the
    ones copied before it are whole and harmless (content-addressed, unreferenced until the rows land)."""
    copied = 0
    for sha, ext in sorted(manifest.blobs.items()):
        if store.blobs.exists(sha, ext):
            continue
        rel = f"{folder}/blobs/{sha}.{ext}"
        data = storage.read_bytes(rel)
        if hashlib.sha256(data).hexdigest() != sha:
            raise BlobCorruptError(f"{storage.url_of(rel)} is corrupt: its bytes do not hash to its name")
        store.blobs.put(data, ext)
        copied += 1
    return copied


def _check_blob_refs(store: Store, files: dict[str, Path], where: str) -> None:
    cur = store.cursor()
    missing = sorted(
        f"{sha}.{ext}"
        for table, path in files.items()
        for sha, ext in _blob_refs(cur, table, _parquet(path))
        if not store.blobs.exists(sha, ext)
    )
    if missing:
        raise BlobNotFoundError(
            f"shard files at {where} reference {len(missing)} blob(s) that are neither shipped nor in "
            f"{store.blobs.root}: {', '.join(missing[:3])}"
        )


def ingested(store: Store, run_id: str | None = None, shard_id: str | None = None) -> list[dict[str, Any]]:
    """The ``shard_outputs`` rows (oldest first), optionally of one run or shard."""
    where, params = [], []
    for column, value in (("run_id", run_id), ("shard_id", shard_id)):
        if value is not None:
            where.append(f"{column} = ?")
            params.append(value)
    sql = (
        "SELECT manifest_sha, shard_id, run_id, stage, attempt, status, host, flow_run_id, manifest_url, "
        "row_counts, rows_added, blobs, blobs_added, ingested_at FROM shard_outputs"
        + (" WHERE " + " AND ".join(where) if where else "")
        + " ORDER BY ingested_at, manifest_sha"
    )
    keys = ("manifest_sha", "shard_id", "run_id", "stage", "attempt", "status", "host", "flow_run_id",
            "manifest_url", "row_counts", "rows_added", "blobs", "blobs_added", "ingested_at")  # fmt: skip
    out = []
    for r in store.cursor().execute(sql, params).fetchall():
        row = dict(zip(keys, r, strict=True))
        row["row_counts"] = json.loads(row["row_counts"] or "{}")
        row["rows_added"] = json.loads(row["rows_added"] or "{}")
        out.append(row)
    return out
