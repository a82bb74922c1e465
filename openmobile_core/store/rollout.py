"""The rollout stage's tables: ``trajectories`` and ``steps``.

A trajectory and its steps are written in one transaction that first removes the trajectory's old
steps, so a replayed episode replaces the earlier one (ids are deterministic from run, task,
strategy and round; steps from the trajectory id and index) and a rerun never duplicates a row.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from openmobile_core.store.db import Store
from openmobile_core.store.records.producer import PRODUCER_COLUMNS, Producer
from openmobile_core.store.records.rollout import MonitorRecord, StepRecord, TrajectoryRecord
from openmobile_core.ui.actions import Action

_TRAJ_COLS = (
    "id, run_id, task_id, app, strategy, round, status, instruction, seed, steps, end_reason, "
    "expert_model, learner_model, agent_claimed_success, verified_success, judge_success, "
    "success_source, success, answer, error_recoveries, interventions, expert_steps, learner_steps, "
    "cost, latency_s, attempts, error, "
    + ", ".join(f"judge_{c}" for c in PRODUCER_COLUMNS)
    + ", final_screenshot_sha"
)
_PREFIXES = ("", "other_", "monitor_", "rewrite_")
_STEP_COLS = (
    "trajectory_id, step_index, actor, action, thought, summary, screenshot_sha, width, height, "
    "hierarchy_sha, state_id, other_action, monitor_deviated, monitor_reason, monitor_summary, "
    "intervention, call_ids, latency_s, cost, distance, error_recovery, raw_response, "
    "rewritten_thought, rewritten_conclusion, "
    + ", ".join(f"{p}{c}" for p in _PREFIXES for c in PRODUCER_COLUMNS)
)
_N = len(PRODUCER_COLUMNS)


def _prefixed(prefix: str, producer: Producer | None) -> dict[str, Any]:
    cols = producer.columns() if producer is not None else dict.fromkeys(PRODUCER_COLUMNS)
    return {f"{prefix}{k}": v for k, v in cols.items()}


def _trajectory_row(t: TrajectoryRecord) -> dict[str, Any]:
    return {
        "id": t.id,
        "run_id": t.run_id,
        "task_id": t.task_id,
        "app": t.app,
        "strategy": t.strategy,
        "round": t.round,
        "status": t.status,
        "instruction": t.instruction,
        "seed": t.seed,
        "steps": t.steps,
        "end_reason": t.end_reason,
        "expert_model": t.expert_model,
        "learner_model": t.learner_model,
        "agent_claimed_success": t.agent_claimed_success,
        "verified_success": t.verified_success,
        "judge_success": t.judge_success,
        "success_source": t.success_source,
        "success": t.success,
        "answer": t.answer,
        "error_recoveries": t.error_recoveries,
        "interventions": t.interventions,
        "expert_steps": t.expert_steps,
        "learner_steps": t.learner_steps,
        "cost": t.cost,
        "latency_s": t.latency_s,
        "attempts": t.attempts,
        "error": t.error[:2000] if t.error else None,
        **_prefixed("judge_", t.judge_producer),
        "final_screenshot_sha": t.final_screenshot_sha,
    }


def _step_row(run_id: str, s: StepRecord) -> dict[str, Any]:
    m = s.monitor
    return {
        "id": s.id,
        "trajectory_id": s.trajectory_id,
        "run_id": run_id,
        "step_index": s.index,
        "actor": s.actor,
        "action": s.action.to_json(),
        "thought": s.thought,
        "summary": s.summary,
        "screenshot_sha": s.screenshot_sha,
        "width": s.screen_size[0],
        "height": s.screen_size[1],
        "hierarchy_sha": s.hierarchy_sha,
        "state_id": s.state_id,
        "other_action": s.other_action.to_json() if s.other_action is not None else None,
        "monitor_deviated": m.deviated if m is not None else None,
        "monitor_reason": m.reason if m is not None else None,
        "monitor_summary": m.summary if m is not None else None,
        "intervention": s.intervention,
        "call_ids": json.dumps(list(s.call_ids)),
        "latency_s": s.latency_s,
        "cost": s.cost,
        "distance": s.distance,
        "error_recovery": s.error_recovery,
        "raw_response": s.raw_response,
        "rewritten_thought": s.rewritten_thought,
        "rewritten_conclusion": s.rewritten_conclusion,
        **_prefixed("", s.producer),
        **_prefixed("other_", s.other_producer),
        **_prefixed("monitor_", m.producer if m is not None else None),
        **_prefixed("rewrite_", s.rewrite_producer),
    }


def _trajectory(r: Sequence[Any]) -> TrajectoryRecord:
    return TrajectoryRecord(
        *r[:27],
        judge_producer=Producer.from_columns(*r[27 : 27 + _N]),
        final_screenshot_sha=r[27 + _N],
    )


def _step(r: Sequence[Any]) -> StepRecord:
    producers = [Producer.from_columns(*r[24 + i * _N : 24 + (i + 1) * _N]) for i in range(len(_PREFIXES))]
    main, other, monitor, rewrite = producers
    assert main is not None, "a stored step always has its producer"
    deviated = r[12]
    return StepRecord(
        trajectory_id=r[0],
        index=r[1],
        actor=r[2],
        action=Action.from_json(r[3]),
        thought=r[4] or "",
        summary=r[5] or "",
        screenshot_sha=r[6],
        screen_size=(r[7], r[8]),
        producer=main,
        hierarchy_sha=r[9],
        state_id=r[10],
        other_action=Action.from_json(r[11]) if r[11] is not None else None,
        other_producer=other,
        monitor=MonitorRecord(deviated, r[13] or "", r[14] or "", monitor) if deviated is not None else None,
        intervention=bool(r[15]),
        call_ids=tuple(json.loads(r[16] or "[]")),
        latency_s=r[17] or 0.0,
        cost=r[18],
        distance=r[19],
        error_recovery=bool(r[20]),
        raw_response=r[21] or "",
        rewritten_thought=r[22],
        rewritten_conclusion=r[23],
        rewrite_producer=rewrite,
    )


class TrajectoryRepo:
    def __init__(self, store: Store) -> None:
        self.store = store

    def replace(self, trajectory: TrajectoryRecord, steps: Sequence[StepRecord]) -> None:
        """Write ``trajectory`` with exactly ``steps`` (an earlier version's steps are removed), atomically."""
        bad = [s.index for s in steps if s.trajectory_id != trajectory.id]
        if bad:
            raise ValueError(f"steps {bad} do not belong to trajectory {trajectory.id}")
        with self.store.transaction() as cur:
            cur.execute("DELETE FROM steps WHERE trajectory_id = ?", [trajectory.id])
            self.store.upsert("trajectories", [_trajectory_row(trajectory)], cur=cur)
            self.store.upsert("steps", [_step_row(trajectory.run_id, s) for s in steps], cur=cur)

    def trajectory(self, tid: str) -> TrajectoryRecord | None:
        row = (
            self.store.cursor()
            .execute(f"SELECT {_TRAJ_COLS} FROM trajectories WHERE id = ?", [tid])
            .fetchone()
        )
        return _trajectory(row) if row else None

    def trajectories(
        self,
        run_id: str,
        *,
        strategy: str | None = None,
        app: str | None = None,
        round: int | None = None,
        status: str | None = None,
    ) -> list[TrajectoryRecord]:
        """In a stable order: strategy, round, app, task."""
        sql = f"SELECT {_TRAJ_COLS} FROM trajectories WHERE run_id = ?"
        params: list[Any] = [run_id]
        for column, value in (("strategy", strategy), ("app", app), ("round", round), ("status", status)):
            if value is not None:
                sql += f" AND {column} = ?"
                params.append(value)
        sql += " ORDER BY strategy, round, app, task_id"
        return [_trajectory(r) for r in self.store.cursor().execute(sql, params).fetchall()]

    def steps(self, trajectory_id: str) -> list[StepRecord]:
        rows = (
            self.store.cursor()
            .execute(
                f"SELECT {_STEP_COLS} FROM steps WHERE trajectory_id = ? ORDER BY step_index",
                [trajectory_id],
            )
            .fetchall()
        )
        return [_step(r) for r in rows]

    def done_task_ids(self, run_id: str, strategy: str, round: int) -> set[str]:
        """Tasks with a finished (``done``) trajectory under ``strategy`` and ``round``."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT task_id FROM trajectories WHERE run_id = ? AND strategy = ? AND round = ? "
                "AND status = 'done'",
                [run_id, strategy, round],
            )
            .fetchall()
        )
        return {r[0] for r in rows}

    def set_rewrites(self, rewrites: Sequence[tuple[str, str, str, Producer]]) -> None:
        """(step id, thought, conclusion, producer) for steps whose reasoning was rewritten."""
        if not rewrites:
            return
        assign = ", ".join(f"rewrite_{c} = ?" for c in PRODUCER_COLUMNS)
        with self.store.transaction() as cur:
            for sid, thought, conclusion, producer in rewrites:
                cur.execute(
                    f"UPDATE steps SET rewritten_thought = ?, rewritten_conclusion = ?, {assign} WHERE id = ?",
                    [thought, conclusion, *producer.columns().values(), sid],
                )
