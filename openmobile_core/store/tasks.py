"""The synthesis stage's tables: ``tasks`` and ``synthesis_sources`` (per-source progress), plus the
exploration lookups synthesis needs (session seeds, a session's screens, transitions with ids).

A source's tasks and its ``done`` mark are written in one transaction, so a source is either done
with all its tasks or not done; ids are deterministic (run, strategy, source, index) and every write
is an upsert, so a rerun adds no rows.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.producer import PRODUCER_COLUMNS, Producer
from openmobile_core.store.records.tasks import Goal, SynthesisSourceRecord, TaskRecord, TaskScoresRecord

GOAL_PRODUCER_COLUMNS = tuple(f"goal_{c}" for c in PRODUCER_COLUMNS)
JUDGE_PRODUCER_COLUMNS = tuple(f"judge_{c}" for c in PRODUCER_COLUMNS)

_TASK_COLS = (
    "id, run_id, app, strategy, source_id, source_screen_id, task_index, instruction, reasoning, goal, "
    "scores, status, reason, provenance, seed, "
    + ", ".join((*PRODUCER_COLUMNS, *GOAL_PRODUCER_COLUMNS, *JUDGE_PRODUCER_COLUMNS))
)
_N = len(PRODUCER_COLUMNS)


def task_id(run_id: str, strategy: str, source_id: str, index: int) -> str:
    return stable_id("task", run_id, strategy, source_id, index)


def source_row_id(run_id: str, strategy: str, source_id: str) -> str:
    return stable_id("synsrc", run_id, strategy, source_id)


def _prefixed(prefix: str, producer: Producer | None) -> dict[str, Any]:
    cols = producer.columns() if producer is not None else dict.fromkeys(PRODUCER_COLUMNS)
    return {f"{prefix}{k}": v for k, v in cols.items()}


def _scores_json(scores: TaskScoresRecord | None) -> str | None:
    if scores is None:
        return None
    return json.dumps(
        {
            "complexity": scores.complexity,
            "clarity": scores.clarity,
            "reasonableness": scores.reasonableness,
            "total": scores.total,
            "reason": scores.reason,
        },
        sort_keys=True,
    )


def _task(row: Sequence[Any]) -> TaskRecord:
    (tid, run, app, strategy, source, screen, index, instruction, reasoning, goal, scores, status, reason,
     provenance, seed) = row[:15]  # fmt: skip
    producers = row[15:]
    judge = Producer.from_columns(*producers[2 * _N : 3 * _N])
    parsed = json.loads(scores) if scores else None
    return TaskRecord(
        id=tid,
        run_id=run,
        app=app,
        strategy=strategy,
        source_screen_id=screen or "",
        index=index,
        instruction=instruction,
        reasoning=reasoning or "",
        goal=Goal.from_json(goal) if goal else Goal(),
        seed=seed,
        producer=Producer.from_columns(*producers[:_N]) or Producer("offline", "unknown", "", ""),
        goal_producer=Producer.from_columns(*producers[_N : 2 * _N]),
        scores=None
        if parsed is None
        else TaskScoresRecord(
            parsed["complexity"], parsed["clarity"], parsed["reasonableness"], parsed.get("reason", ""), judge
        ),
        status=status,
        reason=reason or "",
        provenance=json.loads(provenance) if provenance else {},
        source_id=source,
    )


@dataclass(frozen=True, slots=True)
class SessionStep:
    """One observation of an exploration session with the unique screen it belongs to."""

    observation_id: str
    step: int
    screenshot_sha: str
    screen_id: str | None


@dataclass(frozen=True, slots=True)
class TransitionRef:
    """A recorded transition between two unique screens (what the reverse strategy starts from)."""

    id: str
    session_id: str
    from_observation_id: str
    to_observation_id: str
    action_type: str
    target_label: str | None
    target_bounds: str | None
    from_screen_id: str
    to_screen_id: str


class TaskRepo:
    def __init__(self, store: Store) -> None:
        self.store = store

    # progress -------------------------------------------------------------------------------------------
    def sources(self, run_id: str, app: str, strategy: str) -> dict[str, SynthesisSourceRecord]:
        rows = (
            self.store.cursor()
            .execute(
                "SELECT run_id, app, strategy, source_id, status, error, error_transient, tasks, "
                + ", ".join(PRODUCER_COLUMNS)
                + " FROM synthesis_sources WHERE run_id = ? AND app = ? AND strategy = ?",
                [run_id, app, strategy],
            )
            .fetchall()
        )
        return {
            r[3]: SynthesisSourceRecord(*r[:8], producer=Producer.from_columns(*r[8:]))  # type: ignore[arg-type]
            for r in rows
        }

    def write_source(
        self,
        run_id: str,
        app: str,
        strategy: str,
        source_id: str,
        tasks: Sequence[TaskRecord],
        producer: Producer | None,
    ) -> None:
        """A source's generated tasks (replacing an earlier generation's) and its ``done`` mark, atomically."""
        rows = [self._task_row(t) for t in tasks]
        with self.store.transaction() as cur:
            cur.execute(
                "DELETE FROM tasks WHERE run_id = ? AND strategy = ? AND source_id = ? AND NOT list_contains(?, id)",
                [run_id, strategy, source_id, [r["id"] for r in rows]],
            )
            self.store.upsert("tasks", rows, cur=cur)
            self.store.upsert(
                "synthesis_sources",
                [
                    {
                        "id": source_row_id(run_id, strategy, source_id),
                        "run_id": run_id,
                        "app": app,
                        "strategy": strategy,
                        "source_id": source_id,
                        "status": "done",
                        "error": None,
                        "error_transient": None,
                        "tasks": len(rows),
                        **_prefixed("", producer),
                    }
                ],
                cur=cur,
            )

    def mark_source_failed(
        self, run_id: str, app: str, strategy: str, source_id: str, error: str, *, transient: bool
    ) -> None:
        """Record a failed source; the tasks of an earlier successful generation stay."""
        sid = source_row_id(run_id, strategy, source_id)
        with self.store.transaction() as cur:
            cur.execute(
                "INSERT INTO synthesis_sources (id, run_id, app, strategy, source_id, status, error, "
                "error_transient) VALUES (?, ?, ?, ?, ?, 'failed', ?, ?) ON CONFLICT (id) DO UPDATE SET "
                "status = 'failed', error = excluded.error, error_transient = excluded.error_transient",
                [sid, run_id, app, strategy, source_id, error[:2000], transient],
            )

    # tasks ----------------------------------------------------------------------------------------------
    @staticmethod
    def _task_row(t: TaskRecord) -> dict[str, Any]:
        return {
            "id": t.id,
            "run_id": t.run_id,
            "app": t.app,
            "strategy": t.strategy,
            "source_id": t.source_id,
            "source_screen_id": t.source_screen_id or None,
            "task_index": t.index,
            "instruction": t.instruction,
            "reasoning": t.reasoning,
            "goal": t.goal.to_json(),
            "goal_status": t.goal.status,
            "scores": _scores_json(t.scores),
            "score_total": t.scores.total if t.scores else None,
            "status": t.status,
            "reason": t.reason,
            "provenance": json.dumps(t.provenance, sort_keys=True),
            "seed": t.seed,
            **_prefixed("", t.producer),
            **_prefixed("goal_", t.goal_producer),
            **_prefixed("judge_", t.scores.producer if t.scores else None),
        }

    def tasks(
        self,
        run_id: str,
        app: str | None = None,
        strategy: str | None = None,
        status: str | None = None,
    ) -> list[TaskRecord]:
        """Tasks in a stable order: app, strategy, source, index."""
        sql = f"SELECT {_TASK_COLS} FROM tasks WHERE run_id = ?"
        params: list[Any] = [run_id]
        for column, value in (("app", app), ("strategy", strategy), ("status", status)):
            if value is not None:
                sql += f" AND {column} = ?"
                params.append(value)
        sql += " ORDER BY app, strategy, source_id, task_index"
        return [_task(r) for r in self.store.cursor().execute(sql, params).fetchall()]

    def task(self, tid: str) -> TaskRecord | None:
        row = self.store.cursor().execute(f"SELECT {_TASK_COLS} FROM tasks WHERE id = ?", [tid]).fetchone()
        return _task(row) if row else None

    def put_scores(self, scored: Sequence[tuple[str, TaskScoresRecord]]) -> None:
        if not scored:
            return
        assign = ", ".join(f"{c} = ?" for c in JUDGE_PRODUCER_COLUMNS)
        with self.store.transaction() as cur:
            for tid, scores in scored:
                cur.execute(
                    f"UPDATE tasks SET scores = ?, score_total = ?, {assign} WHERE id = ?",
                    [_scores_json(scores), scores.total, *_prefixed("judge_", scores.producer).values(), tid],
                )

    def apply_filter(self, decisions: Sequence[tuple[str, str, str]]) -> None:
        """(task id, status, reason) for every task of a filter scope, in one transaction."""
        if not decisions:
            return
        with self.store.transaction() as cur:
            cur.executemany(
                "UPDATE tasks SET status = ?, reason = ? WHERE id = ?", [[s, r, t] for t, s, r in decisions]
            )

    def counts(self, run_id: str) -> list[tuple[str, str, str, int]]:
        """(app, strategy, status, count) for the run."""
        return [
            tuple(r)  # type: ignore[misc]
            for r in self.store.cursor()
            .execute(
                "SELECT app, strategy, status, count(*) FROM tasks WHERE run_id = ? "
                "GROUP BY app, strategy, status ORDER BY app, strategy, status",
                [run_id],
            )
            .fetchall()
        ]

    def apps(self, run_id: str) -> list[str]:
        rows = (
            self.store.cursor()
            .execute("SELECT DISTINCT app FROM tasks WHERE run_id = ? ORDER BY app", [run_id])
            .fetchall()
        )
        return [r[0] for r in rows]

    # exploration lookups --------------------------------------------------------------------------------
    def observation_seed(self, observation_id: str) -> int | None:
        """The episode seed of the session that recorded ``observation_id``."""
        row = (
            self.store.cursor()
            .execute(
                "SELECT s.seed FROM observations o JOIN sessions s ON s.id = o.session_id WHERE o.id = ?",
                [observation_id],
            )
            .fetchone()
        )
        return None if row is None or row[0] is None else int(row[0])

    def sessions(self, run_id: str, app: str) -> list[tuple[str, int | None]]:
        """(session id, seed) of the app's completed sessions, by index."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT id, seed FROM sessions WHERE run_id = ? AND app = ? ORDER BY session_index, id",
                [run_id, app],
            )
            .fetchall()
        )
        return [(r[0], None if r[1] is None else int(r[1])) for r in rows]

    def session_steps(self, session_id: str) -> list[SessionStep]:
        """The session's observations in order, each with its unique screen (None: not in the memory)."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT o.id, o.step, o.screenshot_sha, m.screen_id FROM observations o "
                "LEFT JOIN screen_members m ON m.observation_id = o.id WHERE o.session_id = ? ORDER BY o.step, o.id",
                [session_id],
            )
            .fetchall()
        )
        return [SessionStep(*r) for r in rows]

    def screen_transitions(self, run_id: str, app: str) -> list[TransitionRef]:
        """Recorded transitions that changed the screen and joined two different unique screens."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT t.id, t.session_id, t.from_observation_id, t.to_observation_id, t.action_type, "
                "t.target_label, t.target_bounds, a.screen_id, b.screen_id FROM transitions t "
                "JOIN screen_members a ON a.observation_id = t.from_observation_id "
                "JOIN screen_members b ON b.observation_id = t.to_observation_id "
                "JOIN screens sa ON sa.id = a.screen_id AND sa.app = t.app "
                "JOIN screens sb ON sb.id = b.screen_id AND sb.app = t.app "
                "WHERE t.run_id = ? AND t.app = ? AND coalesce(t.changed, true) AND a.screen_id <> b.screen_id "
                "ORDER BY t.session_id, t.step, t.id",
                [run_id, app],
            )
            .fetchall()
        )
        return [TransitionRef(*r) for r in rows]
