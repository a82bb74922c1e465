"""The rollout flow: one task run per shard (an app's accepted tasks, or a slice of them) under one
strategy and round, over the device pool.

Each strategy (and self-evolution round) is its own stage (``rollout.error_intervention``,
``rollout.self_evolution.r1``), so two strategies of one run never share a shard. A shard's params
are what its trajectories depend on: the strategy, the round, its task ids, the rollout config, the
kind of device (only the simulated phone can check a goal) and the expert, learner, monitor, judge
and rewriter models. A done shard with the same params is skipped; any change runs it again, and the
stage inside skips the tasks whose trajectory is done, so only new work plays an episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from prefect import flow, get_run_logger
from prefect.artifacts import create_table_artifact
from prefect.task_runners import ThreadPoolTaskRunner

from flows.entry import configure_process, flow_settings, run_settings
from flows.naming import flow_run_namer, shard_tags, tag_flow_run
from flows.sharding import (
    ShardPlan,
    artifact_key,
    collect,
    finish,
    honour_asked,
    open_shards,
    plan_shards,
    publish_table,
    split_shard_name,
)
from openmobile_core.config import Settings
from openmobile_core.device.pool import parse_spec
from openmobile_core.errors import ConfigError
from openmobile_core.rollout.strategies import needed_seats
from openmobile_core.rollout.summary import strategy_table
from openmobile_core.store import Store
from openmobile_core.store.records.rollout import STRATEGIES, TrajectoryRecord
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo, shard_id
from openmobile_core.store.tasks import TaskRepo
from tasks.retry import with_retries
from tasks.rollout import rollout_shard_task
from tasks.runtime import store_for

FAMILY = "rollout"
MODEL_ROLES = ("expert", "learner", "monitor", "judge", "rewriter")


def rollout_stage(strategy: str, round: int) -> str:
    """The stage key of a strategy: rounds only exist for self-evolution."""
    return f"{FAMILY}.{strategy}.r{round}" if strategy == "self_evolution" else f"{FAMILY}.{strategy}"


def rollout_settings(
    settings: Settings, strategy: str | None = None, round: int | None = None, devices: str | None = None
) -> Settings:
    """``settings`` with the flags applied; ``ConfigError`` for an unknown strategy, or a round asked
    for a strategy that has none (only self-evolution has rounds; the others always play round 0)."""
    if strategy is not None and strategy not in STRATEGIES:
        raise ConfigError(f"unknown rollout strategy {strategy!r}; strategies are {', '.join(STRATEGIES)}")
    settings = settings.with_overrides(
        {"rollout.strategy": strategy, "rollout.round": round, "devices.spec": devices}
    )
    if settings.rollout.strategy != "self_evolution":
        if round:
            raise ConfigError(
                f"--round {round}: only self_evolution has rounds ({settings.rollout.strategy} plays round 0)"
            )
        settings = settings.with_overrides({"rollout.round": 0})
    return settings


def accepted_tasks(settings: Settings, run: str) -> dict[str, list[str]]:
    """App → its accepted task ids, in the store's order."""
    by_app: dict[str, list[str]] = {}
    for t in TaskRepo(store_for(settings.data_dir)).tasks(run, status="accepted"):
        by_app.setdefault(t.app, []).append(t.id)
    return by_app


def shard_tasks(
    settings: Settings, run: str, apps: list[str] | None = None, limit: int | None = None
) -> dict[str, list[str]]:
    """Shard name → task ids: each app's accepted tasks (the first ``limit`` when given), in slices
    of ``rollout.tasks_per_shard`` named ``app:k`` when there is more than one. ``ConfigError`` for a
    run without accepted tasks or an app without any."""
    if limit is not None and limit < 1:
        raise ConfigError(f"--limit {limit}: give a positive number of tasks per app")
    accepted = accepted_tasks(settings, run)
    if not accepted:
        raise ConfigError(f"run {run!r} has no accepted tasks: run `openmobile synthesize --run {run}` first")
    unknown = [a for a in apps or [] if a not in accepted]
    if unknown:
        raise ConfigError(
            f"app(s) {', '.join(unknown)} have no accepted tasks in run {run!r}; "
            f"with accepted tasks: {', '.join(accepted)}"
        )
    size = settings.rollout.tasks_per_shard
    shards: dict[str, list[str]] = {}
    for app in apps or list(accepted):
        ids = accepted[app][:limit] if limit is not None else accepted[app]
        slices = [ids[i : i + size] for i in range(0, len(ids), size)]
        for k, chunk in enumerate(slices):
            shards[app if len(slices) == 1 else f"{app}:{k}"] = chunk
    return shards


def rollout_params(settings: Settings, task_ids: list[str]) -> dict[str, Any]:
    return {
        "strategy": settings.rollout.strategy,
        "round": settings.rollout.round,
        "task_ids": list(task_ids),
        "rollout": settings.rollout.model_dump(mode="json"),
        "device_kind": parse_spec(settings.devices.spec).kind,
        "models": {r: settings.models.role(r).model_dump(mode="json") for r in MODEL_ROLES},
    }


def shard_settings(settings: Settings, params: dict[str, Any]) -> Settings:
    """The settings a shard recorded runs with: its own rollout config over the invocation's."""
    recorded = params.get("rollout", {})
    return settings.with_overrides({f"rollout.{k}": v for k, v in recorded.items()})


def _check_seats(settings: Settings) -> None:
    """The offline seats plan on the simulated phone: on real devices each seat needs a model."""
    if parse_spec(settings.devices.spec).kind == "sim":
        return
    offline = [r for r in needed_seats(settings.rollout.strategy) if settings.models.role(r).is_offline]
    if offline:
        raise ConfigError(
            f"{settings.rollout.strategy} on {settings.devices.spec} needs a model for "
            f"{', '.join(offline)}: the offline backend plans on the simulated phone only "
            f"(set models.{offline[0]}.model)"
        )


@dataclass(frozen=True, slots=True)
class RolloutPlan:
    settings: Settings  # with the run's seed, the strategy and round applied
    stage: str
    shards: ShardPlan
    task_ids: tuple[str, ...]  # every task this call covers, done earlier or not

    @property
    def total(self) -> int:
        return len(self.task_ids)


def plan_rollout(
    settings: Settings,
    run: str,
    *,
    strategy: str | None = None,
    round: int | None = None,
    devices: str | None = None,
    apps: list[str] | None = None,
    limit: int | None = None,
    seed: int | None = None,
    shard_params: dict[str, dict[str, Any]] | None = None,
    redo: bool = False,
) -> RolloutPlan:
    """Check everything before any work starts (strategy, round, run and seed, accepted tasks, apps)
    and plan the shards; writes nothing. ``shard_params`` (shard name → recorded params, what a
    rerun passes) plays exactly those shards with their own task ids and rollout config."""
    settings = rollout_settings(settings, strategy, round, devices)
    settings = run_settings(settings, run, seed, must_exist=True)
    if shard_params:
        first = next(iter(shard_params.values()))
        settings = shard_settings(settings, first)
        tasks = {name: list(p["task_ids"]) for name, p in shard_params.items()}
    else:
        tasks = shard_tasks(settings, run, apps, limit)
    _check_seats(settings)
    stage = rollout_stage(settings.rollout.strategy, settings.rollout.round)
    asked = {name: rollout_params(settings, ids) for name, ids in tasks.items()}
    runs = RunRepo(store_for(settings.data_dir))
    shards = plan_shards(runs, run, stage, asked, honour_asked, redo=redo)
    return RolloutPlan(settings, stage, shards, tuple(t for ids in tasks.values() for t in ids))


@flow(
    name="rollout",
    flow_run_name=flow_run_namer("rollout", "strategy"),
    task_runner=ThreadPoolTaskRunner(max_workers=16),
    log_prints=True,
)
def rollout_flow(
    run: str,
    strategy: str | None = None,
    round: int | None = None,
    apps: list[str] | None = None,
    limit: int | None = None,
    devices: str | None = None,
    seed: int | None = None,
    config: dict[str, Any] | None = None,
    shard_params: dict[str, dict[str, Any]] | None = None,
    redo: bool = False,
) -> dict[str, Any]:
    """Roll out the accepted tasks of ``run`` (``apps``, default every app with accepted tasks; the
    first ``limit`` per app) under ``strategy`` (default ``rollout.strategy``) and ``round``.
    ``shard_params`` reruns those shards with their recorded params; ``redo`` replays tasks whose
    trajectory is done. Returns the stage summary with ``stage``, ``task_ids`` and ``table`` (the
    strategy table over this call's tasks)."""
    settings = flow_settings(config)
    configure_process(settings)
    plan = plan_rollout(
        settings,
        run,
        strategy=strategy,
        round=round,
        devices=devices,
        apps=apps,
        limit=limit,
        seed=seed,
        shard_params=shard_params,
        redo=redo,
    )
    settings = plan.settings
    tag_flow_run(run, plan.stage)
    store = store_for(settings.data_dir)
    open_shards(RunRepo(store), plan.shards)
    cfg = settings.rollout
    get_run_logger().info(
        f"rollout run {run}: {plan.total} task(s) in {len(plan.shards.todo) + len(plan.shards.skipped)} "
        f"shard(s), {len(plan.shards.skipped)} done earlier; strategy {cfg.strategy} round {cfg.round} on "
        f"{settings.devices.spec}; expert {settings.models.expert.model}, learner {settings.models.learner.model}"
    )
    task = with_retries(rollout_shard_task, settings.orchestration)
    futures = {}
    for w in plan.shards.todo:
        app = split_shard_name(w.app)[0]
        with shard_tags(run, plan.stage, app):
            futures[w.app] = task.submit(
                run, w.app, app, w.shard_id, list(w.params["task_ids"]), settings, redo
            )
    summary = collect(plan.stage, run, futures, list(plan.shards.skipped))
    repo = TrajectoryRepo(store)
    played = {t.task_id: t for t in repo.trajectories(run, strategy=cfg.strategy, round=cfg.round)}
    names = [w.app for w in plan.shards.todo] + list(plan.shards.skipped)
    params = {w.app: w.params for w in plan.shards.todo}
    rows = []
    for name in sorted(names):
        ids = params[name]["task_ids"] if name in params else _recorded_tasks(store, run, plan.stage, name)
        rows.append(
            _row(name, cfg.strategy, [played[t] for t in ids if t in played], summary.failed.get(name))
        )
    publish_table(plan.stage, run, rows)
    table = strategy_table(repo, run, list(plan.task_ids))
    if table:
        create_table_artifact(
            table=[_artifact_row(r) for r in table],
            key=artifact_key(FAMILY, run, "strategies"),
            description=f"rollout of run {run}: one row per strategy over the {plan.total} task(s) just rolled out",
        )
    return finish(
        {
            **summary.as_dict(),
            "stage": plan.stage,
            "strategy": cfg.strategy,
            "round": cfg.round,
            "task_ids": list(plan.task_ids),
            "table": table,
        }
    )


def _recorded_tasks(store: Store, run: str, stage: str, name: str) -> list[str]:
    shard = RunRepo(store).shard(shard_id(run, stage, *split_shard_name(name)))
    return list(shard.params.get("task_ids", [])) if shard else []


def _row(name: str, strategy: str, trajs: list[TrajectoryRecord], error: str | None) -> dict[str, Any]:
    """One shard's artifact row: trajectories, success, ER and steps per trajectory, cost, failures."""
    n = len(trajs)
    costs = [t.cost for t in trajs]
    failures = [f"{t.task_id}: {t.error or t.end_reason}"[:120] for t in trajs if t.status == "failed"]
    return {
        "shard": name,
        "app": split_shard_name(name)[0],
        "strategy": strategy,
        "status": "failed" if error else "done",
        "trajectories": n,
        # A failed episode counts as unsuccessful, as in the strategy table.
        "success": f"{sum(bool(t.success) for t in trajs)}/{n}" if n else "",
        "ER/traj": f"{sum(t.error_recoveries for t in trajs) / n:.2f}" if n else "",
        "steps/traj": f"{sum(t.steps for t in trajs) / n:.1f}" if n else "",
        # Unknown when some call's price was: a partial sum would read as the whole cost.
        "cost": "unknown" if None in costs else (f"{sum(c or 0.0 for c in costs):.4f}" if costs else ""),
        "failures": "; ".join(([error[:200]] if error else []) + failures[:3]),
    }


def _artifact_row(row: dict[str, Any]) -> dict[str, Any]:
    """A strategy-table row with plain cells (rates as percentages, lists joined)."""

    def pct(v: float | None) -> str:
        return "" if v is None else f"{v:.0%}"

    return {
        "strategy": row["strategy"],
        "round": row["round"],
        "trajectories": row["trajectories"],
        "failed": row["failed"],
        "success": pct(row["success_rate"]),
        "success source": ", ".join(row.get("success_sources") or ()),
        "verified success": pct(row["verified_success_rate"]),
        "judge success": pct(row["judge_success_rate"]),
        "claimed success": pct(row["claimed_success_rate"]),
        "ER/traj": f"{row['er_per_trajectory']:.2f}",
        "steps/traj": f"{row['steps_per_trajectory']:.1f}",
        "interventions/traj": f"{row['interventions_per_trajectory']:.2f}",
        "cost": "unknown" if row["cost"] is None else f"{row['cost']:.4f}",
    }
