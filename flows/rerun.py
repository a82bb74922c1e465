"""Re-submit a run's failed shards, stage by stage, each with the parameters it recorded (only some
stages or apps when asked): what ``openmobile rerun --failed`` and the ``rerun-failed`` deployment run."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from prefect import flow, get_run_logger

from flows.entry import flow_settings, run_settings
from flows.explore import explore_flow
from flows.memory import memory_flow
from flows.naming import flow_run_namer
from flows.pipeline import STAGES
from flows.rollout import rollout_flow
from flows.sharding import ShardsFailed, summary_of
from flows.synthesize import synthesize_flow
from openmobile_core.config import Settings, check_package, check_run_name
from openmobile_core.errors import ConfigError
from openmobile_core.store.runs import RunRepo, Shard
from tasks.runtime import store_for

# stage → how to rerun its failed shards: (run, shards, seed, config) → the stage's summary.
Rerunner = Callable[[str, list[Shard], int | None, dict[str, Any] | None], dict[str, Any]]


def _rerun_explore(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any] | None) -> dict:
    return summary_of(
        lambda: explore_flow(
            run=run,
            apps=[s.app for s in shards],
            seed=seed,
            config=config,
            shard_params={s.app: s.params for s in shards},
        )
    )


def _rerun_memory(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any] | None) -> dict:
    return summary_of(lambda: memory_flow(run=run, apps=[s.app for s in shards], seed=seed, config=config))


def _rerun_synthesize(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any] | None) -> dict:
    """Each failed shard again with the strategy and source budget it recorded (one flow per strategy)."""
    by_strategy: dict[str, list[Shard]] = {}
    for s in shards:
        by_strategy.setdefault(str(s.params.get("strategy", "memory")), []).append(s)
    summaries = [
        summary_of(
            lambda strategy=strategy, group=group: synthesize_flow(
                run=run,
                apps=[s.app for s in group],
                seed=seed,
                config=config,
                strategy=strategy,
                budgets={s.app: int(s.params["budget"]) for s in group if "budget" in s.params},
            )
        )
        for strategy, group in sorted(by_strategy.items())
    ]
    return _merged(summaries)


def _rerun_rollout(run: str, shards: list[Shard], seed: int | None, config: dict[str, Any] | None) -> dict:
    """Each failed shard again with its recorded strategy, round, task ids and rollout config (the
    shards of one stage share a strategy and round; one flow per recorded rollout config)."""
    by_config: dict[str, list[Shard]] = {}
    for s in shards:
        by_config.setdefault(json.dumps(s.params.get("rollout", {}), sort_keys=True), []).append(s)
    summaries = [
        summary_of(
            lambda group=group: rollout_flow(
                run=run,
                strategy=str(group[0].params["strategy"]),
                round=int(group[0].params.get("round", 0)),
                seed=seed,
                config=config,
                shard_params={_name(s): s.params for s in group},
            )
        )
        for _, group in sorted(by_config.items())
    ]
    return _merged(summaries)


def _name(shard: Shard) -> str:
    return f"{shard.app}:{shard.slice}" if shard.slice else shard.app


def _merged(summaries: list[dict[str, Any]]) -> dict[str, Any]:
    merged = summaries[0]
    for other in summaries[1:]:
        merged["done"].update(other["done"])
        merged["failed"].update(other["failed"])
        merged["skipped"] += other["skipped"]
    return merged


# A shard still "running" here was interrupted: this process holds the store's one read-write
# connection, so the process that marked it (killed, crashed, its host lost) is gone. Left out, a
# killed run's shards would stay running forever and `rerun --failed` would say there is nothing to do.
RERUNNABLE = ("failed", "running")

# Keyed by stage family: a stage ``rollout.<strategy>[.r<round>]`` is rerun by ``rollout``.
RERUNNERS: dict[str, Rerunner] = {
    "explore": _rerun_explore,
    "memory": _rerun_memory,
    "synthesize": _rerun_synthesize,
    "rollout": _rerun_rollout,
}


def stage_family(stage: str) -> str:
    """``rollout.error_intervention`` → ``rollout``; a plain stage is its own family."""
    return stage.split(".", 1)[0]


def _selected(stage: str, wanted: list[str] | None) -> bool:
    """Whether ``stage`` is one of ``wanted`` (a family selects all its stages)."""
    return wanted is None or any(stage == w or stage.startswith(f"{w}.") for w in wanted)


@dataclass(frozen=True, slots=True)
class RerunPlan:
    run: str
    failed: dict[str, list[Shard]]  # stage → its failed shards, in pipeline order


def plan_rerun(
    settings: Settings,
    run: str | None,
    seed: int | None = None,
    stages: list[str] | None = None,
    apps: list[str] | None = None,
) -> RerunPlan:
    """Which shards a rerun re-submits (only those of ``stages`` when given: a stage, or a family
    such as ``rollout`` for all its strategies; only those of ``apps`` when given); checks the run,
    its seed, the apps and that every stage can be rerun before anything starts (``ConfigError``)."""
    if run is not None:
        check_run_name(run)  # before the store is opened: a bad name creates nothing
    for app in apps or []:
        if app.strip():
            check_package(app.strip())
    if not settings.db_path.is_file():
        raise ConfigError(f"no run {run or 'to rerun'} in {settings.data_dir}: it holds no openmobile data")
    runs = RunRepo(store_for(settings.data_dir))
    run = run or runs.latest_run()
    if run is None:
        raise ConfigError(f"no run in {settings.data_dir}")
    run_settings(settings, run, seed, must_exist=True)
    bad = [w for w in stages or [] if stage_family(w) not in STAGES]
    if bad:
        raise ConfigError(f"unknown stage(s) {', '.join(bad)}; stages are {', '.join(STAGES)}")
    if apps is not None:
        apps = [a.strip() for a in apps if a.strip()]
        if not apps:
            raise ConfigError("--apps names no package: give comma-separated packages, or leave it out")
        known = {s.app for s in runs.shards(run_id=run)}
        unknown = [a for a in apps if a not in known]
        if unknown:
            raise ConfigError(
                f"run {run} has no shard of app(s) {', '.join(unknown)}; its apps: {', '.join(sorted(known))}"
            )
    shards = [
        s
        for s in runs.shards(run_id=run)
        if s.status in RERUNNABLE and _selected(s.stage, stages) and (apps is None or s.app in apps)
    ]
    unknown = sorted({s.stage for s in shards if stage_family(s.stage) not in RERUNNERS})
    if unknown:
        raise ConfigError(f"cannot rerun stage(s) {', '.join(unknown)} yet")
    order = sorted({s.stage for s in shards}, key=lambda st: (STAGES.index(stage_family(st)), st))
    return RerunPlan(run, {stage: [s for s in shards if s.stage == stage] for stage in order})


@flow(name="rerun", flow_run_name=flow_run_namer("rerun"), log_prints=True)
def rerun_flow(
    run: str | None = None,
    seed: int | None = None,
    config: dict[str, Any] | None = None,
    stages: list[str] | None = None,
    apps: list[str] | None = None,
) -> dict:
    """Re-submit the failed shards of ``run`` (default: the latest; only ``stages`` / ``apps`` when
    given) under the same run id; returns ``{stage: summary}``. Done shards are never touched."""
    settings = flow_settings(config)
    plan = plan_rerun(settings, run, seed, stages, apps)
    summaries: dict[str, Any] = {}
    for stage, shards in plan.failed.items():
        get_run_logger().info(f"re-submitting {len(shards)} failed {stage} shard(s) of run {plan.run}")
        summaries[stage] = RERUNNERS[stage_family(stage)](plan.run, shards, seed, config)
    if any(s["failed"] for s in summaries.values()):
        raise ShardsFailed(summaries)  # the rerun's flow run ends Failed while shards stay failed
    return summaries
