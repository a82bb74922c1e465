"""Re-submit a run's failed shards, stage by stage, each with the parameters it recorded."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from prefect import flow

from flows.entry import run_settings
from flows.explore import explore_flow
from flows.memory import memory_flow
from flows.pipeline import STAGES
from flows.synthesize import synthesize_flow
from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError
from openmobile_core.store.runs import RunRepo, Shard
from tasks.runtime import store_for

# stage → how to rerun its failed shards: (run, shards, seed, config) → the stage's summary.
Rerunner = Callable[[str, list[Shard], int | None, dict[str, Any]], dict[str, Any]]


def _rerun_explore(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any]) -> dict:
    return explore_flow(
        run=run,
        apps=[s.app for s in shards],
        seed=seed,
        config=config,
        shard_params={s.app: s.params for s in shards},
    )


def _rerun_memory(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any]) -> dict:
    return memory_flow(run=run, apps=[s.app for s in shards], seed=seed, config=config)


def _rerun_synthesize(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any]) -> dict:
    """Each failed shard again with the strategy and source budget it recorded (one flow per strategy)."""
    by_strategy: dict[str, list[Shard]] = {}
    for s in shards:
        by_strategy.setdefault(str(s.params.get("strategy", "memory")), []).append(s)
    summaries = [
        synthesize_flow(
            run=run,
            apps=[s.app for s in group],
            seed=seed,
            config=config,
            strategy=strategy,
            budgets={s.app: int(s.params["budget"]) for s in group if "budget" in s.params},
        )
        for strategy, group in sorted(by_strategy.items())
    ]
    merged = summaries[0]
    for other in summaries[1:]:
        merged["done"].update(other["done"])
        merged["failed"].update(other["failed"])
        merged["skipped"] += other["skipped"]
    return merged


RERUNNERS: dict[str, Rerunner] = {
    "explore": _rerun_explore,
    "memory": _rerun_memory,
    "synthesize": _rerun_synthesize,
}


@dataclass(frozen=True, slots=True)
class RerunPlan:
    run: str
    failed: dict[str, list[Shard]]  # stage → its failed shards, in pipeline order


def plan_rerun(settings: Settings, run: str | None, seed: int | None = None) -> RerunPlan:
    """Which shards a rerun re-submits; checks the run, its seed and that every stage can be rerun
    before anything starts (``ConfigError`` otherwise)."""
    runs = RunRepo(store_for(settings.data_dir))
    run = run or runs.latest_run()
    if run is None:
        raise ConfigError(f"no run in {settings.data_dir}")
    run_settings(settings, run, seed, must_exist=True)
    shards = runs.shards(run_id=run, status="failed")
    unknown = sorted({s.stage for s in shards} - set(RERUNNERS))
    if unknown:
        raise ConfigError(f"cannot rerun stage(s) {', '.join(unknown)} yet")
    failed = {stage: [s for s in shards if s.stage == stage] for stage in STAGES}
    return RerunPlan(run, {stage: found for stage, found in failed.items() if found})


@flow(name="rerun", log_prints=True)
def rerun_flow(run: str | None = None, seed: int | None = None, config: dict[str, Any] | None = None) -> dict:
    """Re-submit the failed shards of ``run`` (default: the latest); returns ``{stage: summary}``."""
    settings = Settings.model_validate(config or {})
    plan = plan_rerun(settings, run, seed)
    summaries: dict[str, Any] = {}
    for stage, shards in plan.failed.items():
        print(f"re-submitting {len(shards)} failed {stage} shard(s) of run {plan.run}")
        summaries[stage] = RERUNNERS[stage](plan.run, shards, seed, config or {})
    return summaries
