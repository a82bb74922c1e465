"""The run's strategy table (the paper's Table 5 measured): per strategy and round, success by the
chosen source, verified success, error recoveries, steps, interventions and cost per trajectory."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from openmobile_core.store.records.rollout import STRATEGIES, TrajectoryRecord
from openmobile_core.store.rollout import TrajectoryRepo


def _rate(values: list[bool]) -> float | None:
    return sum(values) / len(values) if values else None


def _row(strategy: str, round: int, group: list[TrajectoryRecord]) -> dict[str, Any]:
    n = len(group)
    verified = [bool(t.verified_success) for t in group if t.verified_success is not None]
    judged = [bool(t.judge_success) for t in group if t.judge_success is not None]
    costs = [t.cost for t in group]
    return {
        "strategy": strategy,
        "round": round,
        "trajectories": n,
        "failed": sum(t.status == "failed" for t in group),
        # A failed episode (no valid policy reply) counts as unsuccessful, not as missing.
        "success_rate": sum(bool(t.success) for t in group) / n,
        "verified_success_rate": _rate(verified),
        "verified": len(verified),
        "judge_success_rate": _rate(judged),
        "claimed_success_rate": sum(bool(t.agent_claimed_success) for t in group) / n,
        "success_sources": sorted({t.success_source for t in group if t.success_source}),
        "er_per_trajectory": sum(t.error_recoveries for t in group) / n,
        "steps_per_trajectory": sum(t.steps for t in group) / n,
        "interventions": sum(t.interventions for t in group),
        "interventions_per_trajectory": sum(t.interventions for t in group) / n,
        # None when some call's price is unknown: a partial sum would read as the whole cost.
        "cost": None if any(c is None for c in costs) else float(sum(c for c in costs if c is not None)),
    }


def strategy_table(
    repo: TrajectoryRepo, run_id: str, task_ids: Iterable[str] | None = None
) -> list[dict[str, Any]]:
    """One row per (strategy, round) that has trajectories, in the paper's strategy order; only the
    tasks in ``task_ids`` when given (so strategies are compared on the same tasks)."""
    wanted = set(task_ids) if task_ids is not None else None
    groups: dict[tuple[str, int], list[TrajectoryRecord]] = {}
    for t in repo.trajectories(run_id):
        if wanted is None or t.task_id in wanted:
            groups.setdefault((t.strategy, t.round), []).append(t)
    order = {s: i for i, s in enumerate(STRATEGIES)}
    keys = sorted(groups, key=lambda k: (order.get(k[0], len(order)), k[1]))
    return [_row(strategy, round, groups[(strategy, round)]) for strategy, round in keys]


def format_table(rows: list[dict[str, Any]]) -> str:
    """A fixed-width text rendering for the CLI and logs."""
    head = f"{'strategy':<20}{'round':>6}{'n':>5}{'success':>9}{'verified':>10}{'ER/traj':>9}{'steps':>7}{'interv':>8}{'cost':>9}"
    lines = [head]

    def pct(v: float | None) -> str:
        return "-" if v is None else f"{v:.0%}"

    for r in rows:
        cost = "-" if r["cost"] is None else f"{r['cost']:.4f}"
        lines.append(
            f"{r['strategy']:<20}{r['round']:>6}{r['trajectories']:>5}{pct(r['success_rate']):>9}"
            f"{pct(r['verified_success_rate']):>10}{r['er_per_trajectory']:>9.2f}"
            f"{r['steps_per_trajectory']:>7.1f}{r['interventions']:>8}{cost:>9}"
        )
    return "\n".join(lines)
