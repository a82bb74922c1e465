"""Runs, shards and metrics: what was asked, how far each unit of work got, what it measured."""

from __future__ import annotations

import json
from dataclasses import dataclass
from datetime import datetime
from typing import Any, Literal

from openmobile_core import __version__
from openmobile_core.config import check_run_name
from openmobile_core.errors import StoreError
from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id

ShardStatus = Literal["pending", "running", "done", "failed"]


@dataclass(frozen=True, slots=True)
class Shard:
    id: str
    run_id: str
    stage: str
    app: str
    slice: str
    status: str
    attempts: int
    last_error: str | None
    params: dict[str, Any]
    flow_run_id: str | None
    started_at: datetime | None
    finished_at: datetime | None


def shard_id(run_id: str, stage: str, app: str, slice_: str = "") -> str:
    return stable_id("shard", run_id, stage, app, slice_)


validate_run_name = check_run_name  # the one rule (openmobile_core.config), for the CLI and every flow


class RunRepo:
    def __init__(self, store: Store) -> None:
        self.store = store

    def ensure_run(self, name: str, config: dict[str, Any], seed: int) -> str:
        """Create the run (id = its name) or keep the existing one; returns the id.

        A run has one seed: continuing it with another is refused (``StoreError``), never recorded."""
        validate_run_name(name)
        with self.store.transaction() as cur:
            row = cur.execute("SELECT seed FROM runs WHERE id = ?", [name]).fetchone()
            if row is not None and row[0] is not None and int(row[0]) != seed:
                raise StoreError(f"run {name!r} has seed {row[0]}; it cannot continue with seed {seed}")
            cur.execute(
                "INSERT INTO runs (id, config, seed, code_version) VALUES (?, ?, ?, ?) "
                "ON CONFLICT (id) DO UPDATE SET updated_at = now()",
                [name, json.dumps(config, sort_keys=True, default=str), seed, __version__],
            )
        return name

    def get_run(self, run_id: str) -> dict[str, Any] | None:
        row = (
            self.store.cursor()
            .execute("SELECT id, config, seed, code_version, created_at FROM runs WHERE id = ?", [run_id])
            .fetchone()
        )
        if row is None:
            return None
        return {
            "id": row[0],
            "config": json.loads(row[1]) if row[1] else {},
            "seed": row[2],
            "code_version": row[3],
            "created_at": row[4],
        }

    def latest_run(self) -> str | None:
        row = self.store.cursor().execute("SELECT id FROM runs ORDER BY updated_at DESC LIMIT 1").fetchone()
        return row[0] if row else None

    # shards -------------------------------------------------------------------------------------
    def ensure_shard(
        self, run_id: str, stage: str, app: str, slice_: str = "", params: dict | None = None
    ) -> str:
        """Create the shard with ``params``, or keep the existing one and its params untouched (a
        change of parameters is the flow's decision: ``set_params`` once it is accepted)."""
        sid = shard_id(run_id, stage, app, slice_)
        with self.store.transaction() as cur:
            cur.execute(
                "INSERT INTO shards (id, run_id, stage, app, slice, status, params) VALUES (?, ?, ?, ?, ?, 'pending', ?) "
                "ON CONFLICT (id) DO NOTHING",
                [sid, run_id, stage, app, slice_, json.dumps(params or {}, sort_keys=True)],
            )
        return sid

    def set_params(self, sid: str, params: dict[str, Any]) -> None:
        """Record the parameters a shard is about to run with (e.g. an extended session budget)."""
        with self.store.transaction() as cur:
            cur.execute(
                "UPDATE shards SET params = ? WHERE id = ?", [json.dumps(params, sort_keys=True), sid]
            )

    def mark_running(self, sid: str, flow_run_id: str | None = None, task_run_id: str | None = None) -> None:
        with self.store.transaction() as cur:
            cur.execute(
                "UPDATE shards SET status = 'running', attempts = attempts + 1, started_at = current_timestamp, "
                "finished_at = NULL, flow_run_id = coalesce(?, flow_run_id), task_run_id = coalesce(?, task_run_id) "
                "WHERE id = ?",
                [flow_run_id, task_run_id, sid],
            )

    def mark_done(self, sid: str) -> None:
        with self.store.transaction() as cur:
            cur.execute(
                "UPDATE shards SET status = 'done', last_error = NULL, finished_at = current_timestamp WHERE id = ?",
                [sid],
            )

    def mark_failed(self, sid: str, error: str) -> None:
        with self.store.transaction() as cur:
            cur.execute(
                "UPDATE shards SET status = 'failed', last_error = ?, finished_at = current_timestamp WHERE id = ?",
                [error[:2000], sid],
            )

    def shards(
        self,
        run_id: str | None = None,
        stage: str | None = None,
        status: str | None = None,
        shard_id: str | None = None,
    ) -> list[Shard]:
        where, params = [], []
        for column, value in (("run_id", run_id), ("stage", stage), ("status", status), ("id", shard_id)):
            if value is not None:
                where.append(f"{column} = ?")
                params.append(value)
        sql = (
            "SELECT id, run_id, stage, app, slice, status, attempts, last_error, params, flow_run_id, "
            "started_at, finished_at FROM shards"
            + (" WHERE " + " AND ".join(where) if where else "")
            + " ORDER BY run_id, stage, app, slice"
        )
        return [
            Shard(
                id=r[0],
                run_id=r[1],
                stage=r[2],
                app=r[3],
                slice=r[4],
                status=r[5],
                attempts=r[6],
                last_error=r[7],
                params=json.loads(r[8]) if r[8] else {},
                flow_run_id=r[9],
                started_at=r[10],
                finished_at=r[11],
            )
            for r in self.store.cursor().execute(sql, params).fetchall()
        ]

    def shard(self, sid: str) -> Shard | None:
        found = self.shards(shard_id=sid)
        return found[0] if found else None

    # metrics ------------------------------------------------------------------------------------
    def put_metrics(self, run_id: str, stage: str, app: str, values: dict[str, float]) -> None:
        rows = [
            {
                "id": stable_id("metric", run_id, stage, app, name),
                "run_id": run_id,
                "stage": stage,
                "app": app,
                "name": name,
                "value": float(value),
            }
            for name, value in values.items()
        ]
        self.store.upsert("metrics", rows)

    def metrics(self, run_id: str, stage: str | None = None) -> list[dict[str, Any]]:
        sql = "SELECT stage, app, name, value FROM metrics WHERE run_id = ?"
        params: list[Any] = [run_id]
        if stage:
            sql += " AND stage = ?"
            params.append(stage)
        sql += " ORDER BY stage, app, name"
        return [
            {"stage": r[0], "app": r[1], "name": r[2], "value": r[3]}
            for r in self.store.cursor().execute(sql, params).fetchall()
        ]
