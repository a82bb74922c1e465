"""Every table of a store as sorted plain rows, minus the columns that honestly differ between runs.

Used to prove that a run with faults, kills or reruns ends with the same data as a clean run with the
same seed (``tests/reliability``): the timing, attempt and Prefect-id columns differ by design, every
other value must not.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from openmobile_core.store.db import Store

# Columns that record how a row was reached, not what it holds. "*" applies to every table.
VOLATILE: Mapping[str, frozenset[str]] = {
    "*": frozenset({"created_at", "updated_at", "applied_at", "started_at", "finished_at", "ingested_at"}),
    "runs": frozenset({"config", "code_version"}),  # a faulty run's config carries its fault knobs
    "shards": frozenset({"attempts", "last_error", "flow_run_id", "task_run_id"}),
    "llm_calls": frozenset({"latency_s", "attempts"}),
    "steps": frozenset({"latency_s"}),
    "trajectories": frozenset({"latency_s", "attempts"}),
    "sessions": frozenset({"device_serial"}),  # a quarantined device's shard moves to another one
    # blobs_added: how many of the shard's blobs were new to the store when it was ingested; blobs are
    # shared by content (a launcher screenshot), so it depends on which shard's ingest came first.
    "shard_outputs": frozenset(
        {"host", "flow_run_id", "manifest_url", "attempt", "manifest_sha", "blobs_added"}
    ),
}

SKIPPED_TABLES = frozenset({"schema_version"})


def table_names(store: Store) -> list[str]:
    rows = (
        store.cursor()
        .execute("SELECT table_name FROM information_schema.tables WHERE table_schema = 'main' ORDER BY 1")
        .fetchall()
    )
    return [r[0] for r in rows if r[0] not in SKIPPED_TABLES]


def compared_columns(
    store: Store, table: str, volatile: Mapping[str, frozenset[str]] = VOLATILE
) -> list[str]:
    skip = volatile.get("*", frozenset()) | volatile.get(table, frozenset())
    rows = (
        store.cursor()
        .execute(
            "SELECT column_name FROM information_schema.columns WHERE table_name = ? ORDER BY ordinal_position",
            [table],
        )
        .fetchall()
    )
    return [r[0] for r in rows if r[0] not in skip]


def table_rows(
    store: Store, table: str, volatile: Mapping[str, frozenset[str]] = VOLATILE
) -> list[tuple[Any, ...]]:
    """``table``'s rows over its compared columns, sorted (a list, so duplicates would show)."""
    columns = compared_columns(store, table, volatile)
    if not columns:
        return []
    quoted = ", ".join(f'"{c}"' for c in columns)
    rows = store.cursor().execute(f'SELECT {quoted} FROM "{table}"').fetchall()
    return sorted((tuple(_plain(v) for v in row) for row in rows), key=repr)


def dump(store: Store, volatile: Mapping[str, frozenset[str]] = VOLATILE) -> dict[str, list[tuple[Any, ...]]]:
    """Every table's compared rows (``table_rows``), by table name."""
    return {table: table_rows(store, table, volatile) for table in table_names(store)}


def _plain(value: Any) -> Any:
    # Lists (embeddings) and dicts are unhashable and compare fine as their repr-stable forms.
    if isinstance(value, list):
        return tuple(_plain(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, _plain(v)) for k, v in value.items()))
    return value
