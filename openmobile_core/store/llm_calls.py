"""Model calls: one row per logical call and run — the response cache and the cost ledger."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id

CallStatus = Literal["ok", "invalid", "error"]


@dataclass(frozen=True, slots=True)
class LlmCallRecord:
    """What one logical call (its retries and re-asks included) asked, got and cost."""

    request_hash: str
    role: str
    model: str
    status: CallStatus
    run_id: str | None = None
    shard_id: str | None = None
    prompt_id: str | None = None
    prompt_version: str | None = None
    response: str | None = None
    error: str | None = None
    tokens_in: int | None = None
    tokens_out: int | None = None
    cost: float | None = None
    cost_known: bool = False
    latency_s: float | None = None
    attempts: int = 0
    reasks: int = 0

    @property
    def id(self) -> str:
        # Per run, so each run's ledger keeps what it paid even when another run made the same call.
        return stable_id("llm", self.request_hash, self.run_id)


@dataclass(frozen=True, slots=True)
class CachedReply:
    call_id: str
    response: str
    tokens_in: int | None
    tokens_out: int | None
    cost: float | None


@dataclass(frozen=True, slots=True)
class CostRow:
    """Spend of one (role, model): ``cost`` sums the calls whose price is known."""

    role: str
    model: str
    calls: int
    failed: int
    tokens_in: int
    tokens_out: int
    cost: float | None
    unpriced_calls: int
    attempts: int
    latency_s: float


class LlmCallRepo:
    def __init__(self, store: Store) -> None:
        self.store = store

    def record(self, rec: LlmCallRecord) -> str:
        self.record_many([rec])
        return rec.id

    def record_many(self, recs: list[LlmCallRecord]) -> None:
        """Upsert many rows in one transaction (the ledger writer's batch)."""
        self.store.upsert("llm_calls", [_row(rec) for rec in recs])

    def lookup(self, request_hash: str) -> CachedReply | None:
        """The newest successful reply to this exact request, from any run."""
        row = (
            self.store.cursor()
            .execute(
                "SELECT id, response, tokens_in, tokens_out, cost FROM llm_calls "
                "WHERE request_hash = ? AND status = 'ok' AND response IS NOT NULL "
                "ORDER BY created_at DESC LIMIT 1",
                [request_hash],
            )
            .fetchone()
        )
        if row is None:
            return None
        return CachedReply(call_id=row[0], response=row[1], tokens_in=row[2], tokens_out=row[3], cost=row[4])

    def lookup_many(self, request_hashes: list[str]) -> dict[str, CachedReply]:
        """``lookup`` of many requests in one query: hash → reply, for those that have one."""
        if not request_hashes:
            return {}
        rows = (
            self.store.cursor()
            .execute(
                "SELECT request_hash, id, response, tokens_in, tokens_out, cost FROM llm_calls "
                "WHERE request_hash IN (SELECT unnest(?::VARCHAR[])) AND status = 'ok' "
                "AND response IS NOT NULL "
                "QUALIFY row_number() OVER (PARTITION BY request_hash ORDER BY created_at DESC) = 1",
                [list(request_hashes)],
            )
            .fetchall()
        )
        return {
            r[0]: CachedReply(call_id=r[1], response=r[2], tokens_in=r[3], tokens_out=r[4], cost=r[5])
            for r in rows
        }

    def calls(self, run_id: str | None = None, status: str | None = None) -> list[LlmCallRecord]:
        where, params = [], []
        for column, value in (("run_id", run_id), ("status", status)):
            if value is not None:
                where.append(f"{column} = ?")
                params.append(value)
        sql = (
            "SELECT request_hash, role, model, status, run_id, shard_id, prompt_id, prompt_version, response, "
            "error, tokens_in, tokens_out, cost, cost_known, latency_s, attempts, reasks FROM llm_calls"
            + (" WHERE " + " AND ".join(where) if where else "")
            + " ORDER BY created_at, id"
        )
        return [
            LlmCallRecord(
                request_hash=r[0],
                role=r[1],
                model=r[2],
                status=r[3],
                run_id=r[4],
                shard_id=r[5],
                prompt_id=r[6],
                prompt_version=r[7],
                response=r[8],
                error=r[9],
                tokens_in=r[10],
                tokens_out=r[11],
                cost=r[12],
                cost_known=bool(r[13]),
                latency_s=r[14],
                attempts=r[15] or 0,
                reasks=r[16] or 0,
            )
            for r in self.store.cursor().execute(sql, params).fetchall()
        ]

    def costs(self, run_id: str | None = None) -> list[CostRow]:
        """Tokens and cost per role and model (all runs, or one)."""
        sql = (
            "SELECT role, model, count(*), count(*) FILTER (WHERE status <> 'ok'), "
            "coalesce(sum(tokens_in), 0), coalesce(sum(tokens_out), 0), "
            "sum(cost) FILTER (WHERE cost_known), count(*) FILTER (WHERE NOT coalesce(cost_known, false)), "
            "coalesce(sum(attempts), 0), coalesce(sum(latency_s), 0) FROM llm_calls"
            + (" WHERE run_id = ?" if run_id is not None else "")
            + " GROUP BY role, model ORDER BY role, model"
        )
        params = [run_id] if run_id is not None else []
        return [
            CostRow(
                role=r[0],
                model=r[1],
                calls=r[2],
                failed=r[3],
                tokens_in=int(r[4]),
                tokens_out=int(r[5]),
                cost=float(r[6]) if r[6] is not None else None,
                unpriced_calls=r[7],
                attempts=int(r[8]),
                latency_s=float(r[9]),
            )
            for r in self.store.cursor().execute(sql, params).fetchall()
        ]

    def shard_costs(self, run_id: str) -> dict[str, tuple[int, float | None]]:
        """shard id → (model calls, cost) of one run; cost None when some call's price is unknown
        (a partial sum would read as the whole cost)."""
        sql = (
            "SELECT shard_id, count(*), sum(cost) FILTER (WHERE cost_known), "
            "count(*) FILTER (WHERE NOT coalesce(cost_known, false)) FROM llm_calls "
            "WHERE run_id = ? AND shard_id IS NOT NULL GROUP BY shard_id"
        )
        return {
            r[0]: (int(r[1]), None if r[3] else float(r[2] or 0.0))
            for r in self.store.cursor().execute(sql, [run_id]).fetchall()
        }


def _row(rec: LlmCallRecord) -> dict[str, object]:
    """The ``llm_calls`` row of one record."""
    return {
        "id": rec.id,
        "request_hash": rec.request_hash,
        "run_id": rec.run_id,
        "shard_id": rec.shard_id,
        "role": rec.role,
        "model": rec.model,
        "prompt_id": rec.prompt_id,
        "prompt_version": rec.prompt_version,
        "status": rec.status,
        "response": rec.response,
        "error": rec.error[:4000] if rec.error else rec.error,
        "tokens_in": rec.tokens_in,
        "tokens_out": rec.tokens_out,
        "cost": rec.cost,
        "cost_known": rec.cost_known,
        "latency_s": rec.latency_s,
        "attempts": rec.attempts,
        "reasks": rec.reasks,
    }
