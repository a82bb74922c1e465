"""Dataset statistics of a run next to the paper's (§4, Table 1/appendix): sizes, lengths, reasoning,
error recovery, success by signal, coverage of apps and functionalities, and model cost."""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path

from openmobile_core.analysis.plots import bar_chart
from openmobile_core.store import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.tasks import TaskRepo

# The paper's dataset (OpenMobile, §4): what a run's numbers are compared with.
PAPER = {
    "instructions": 2800,
    "steps": 34000,
    "apps": 20,
    "steps_per_trajectory": 12.2,
    "reasoning_words_per_step": 129,
}


@dataclass(frozen=True, slots=True)
class DatasetStats:
    """``kept`` trajectories are the successful ones (what an export trains on); ``samples`` their
    expert steps. Ratios are None when their denominator is zero; cost is None when no call was priced."""

    run_id: str
    instructions: int
    instructions_generated: int
    trajectories: int
    trajectories_failed: int
    kept_trajectories: int
    steps: int
    samples: int
    steps_per_trajectory: float | None
    reasoning_words_per_step: float | None
    error_recoveries_per_trajectory: dict[str, float]
    interventions_per_trajectory: dict[str, float]
    success_by_strategy: dict[str, float]
    success_by_source: dict[str, dict[str, float | int]]
    apps: int
    app_names: tuple[str, ...]
    functionalities: int
    functionalities_touched: int | None
    instructions_by_strategy: dict[str, int]
    cost: float | None
    unpriced_calls: int
    cost_per_accepted_task: float | None
    cost_per_kept_step: float | None
    cost_by_role: dict[str, float | None] = field(default_factory=dict)
    paper: dict[str, float] = field(default_factory=lambda: dict(PAPER))

    def to_dict(self) -> dict:
        return asdict(self)


def _ratio(a: float, b: float) -> float | None:
    return round(a / b, 6) if b else None


def _words(text: str | None) -> int:
    return len((text or "").split())


def dataset_stats(store: Store, run_id: str) -> DatasetStats:
    """The statistics of ``run_id`` as the store holds it now (every strategy and round)."""
    tasks = TaskRepo(store).tasks(run_id)
    accepted = [t for t in tasks if t.status == "accepted"]
    repo = TrajectoryRepo(store)
    trajectories = repo.trajectories(run_id)
    done = [t for t in trajectories if t.status == "done"]
    kept = [t for t in done if t.success]
    words, steps, samples = 0, 0, 0
    states: set[str] = set()
    for t in done:
        for s in repo.steps(t.id):
            steps += 1
            words += _words(s.rewritten_thought or s.thought)
            if s.state_id:
                states.add(s.state_id)
            samples += t.success is True and s.actor == "expert"
    by_strategy: dict[str, list] = defaultdict(list)
    for t in done:
        by_strategy[t.strategy].append(t)
    signals = {
        "checks": lambda t: t.verified_success,
        "judge": lambda t: t.judge_success,
        "claimed": lambda t: t.agent_claimed_success,
    }
    by_source: dict[str, dict[str, float | int]] = {}
    for name, get in signals.items():
        known = [get(t) for t in done if get(t) is not None]
        by_source[name] = {"known": len(known), "success_rate": _ratio(sum(known), len(known))}
    memory = MemoryRepo(store)
    funcs = memory.functionalities(run_id)
    screens = memory.screens(run_id)
    touched_screens = {s.id for s in screens if s.gt_state_id and s.gt_state_id in states}
    costs = LlmCallRepo(store).costs(run_id)
    priced = [c.cost for c in costs if c.cost is not None]
    total = round(sum(priced), 6) if priced else None
    by_role: dict[str, float | None] = {}
    for c in costs:
        by_role[c.role] = None if c.cost is None else round((by_role.get(c.role) or 0.0) + c.cost, 6)
    apps = sorted({t.app for t in done} | {t.app for t in accepted})
    return DatasetStats(
        run_id=run_id,
        instructions=len(accepted),
        instructions_generated=len(tasks),
        trajectories=len(done),
        trajectories_failed=len(trajectories) - len(done),
        kept_trajectories=len(kept),
        steps=steps,
        samples=samples,
        steps_per_trajectory=_ratio(steps, len(done)),
        reasoning_words_per_step=_ratio(words, steps),
        error_recoveries_per_trajectory={
            k: round(sum(t.error_recoveries for t in v) / len(v), 6) for k, v in sorted(by_strategy.items())
        },
        interventions_per_trajectory={
            k: round(sum(t.interventions for t in v) / len(v), 6) for k, v in sorted(by_strategy.items())
        },
        success_by_strategy={
            k: round(sum(bool(t.success) for t in v) / len(v), 6) for k, v in sorted(by_strategy.items())
        },
        success_by_source=by_source,
        apps=len(apps),
        app_names=tuple(apps),
        functionalities=len(funcs),
        # Ground truth of the simulated phone only: a real device records no state ids.
        functionalities_touched=sum(f.screen_id in touched_screens for f in funcs) if states else None,
        instructions_by_strategy=dict(sorted(Counter(t.strategy for t in accepted).items())),
        cost=total,
        unpriced_calls=sum(c.unpriced_calls for c in costs),
        cost_per_accepted_task=_ratio(total, len(accepted)) if total is not None else None,
        cost_per_kept_step=_ratio(total, samples) if total is not None else None,
        cost_by_role=by_role,
    )


def write_stats(stats: DatasetStats, out: Path) -> dict[str, Path]:
    """``stats.json`` and a plot of error recoveries per trajectory by strategy (when there are any)."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {"json": out / "stats.json"}
    paths["json"].write_text(json.dumps(stats.to_dict(), indent=2) + "\n", encoding="utf-8")
    if stats.error_recoveries_per_trajectory:
        paths["plot"] = bar_chart(
            stats.error_recoveries_per_trajectory, out / "stats_error_recovery.png",
            xlabel="error recoveries per trajectory", title=f"run {stats.run_id}: error recovery by strategy",
        )  # fmt: skip
    return paths
