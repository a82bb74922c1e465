"""The memory flow: one task run per app shard (dedup → annotate → embed → index).

A memory shard's params are what its result depends on: the app's explored observations, the
memory config and the annotator. A done shard with the same params is skipped (the rule every
flow shares); a change to any of them (e.g. an extended exploration, another annotator) runs it
again, and every step is idempotent, so only the new work costs anything.
"""

from __future__ import annotations

from typing import Any

from prefect import flow, get_run_logger
from prefect.task_runners import ThreadPoolTaskRunner

from flows.entry import configure_process, flow_settings, run_settings
from flows.naming import flow_run_namer, shard_tags, tag_flow_run
from flows.sharding import collect, finish, honour_asked, open_shards, plan_shards, publish_table
from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError
from openmobile_core.memory.build import ALL_APPS
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.runs import RunRepo
from tasks.memory import memory_app_task
from tasks.retry import with_retries
from tasks.runtime import store_for

STAGE = "memory"


def memory_params(settings: Settings, observations: int) -> dict[str, Any]:
    return {
        "observations": observations,
        "memory": settings.memory.model_dump(mode="json"),
        "annotator": settings.models.annotator.model_dump(mode="json"),
    }


def memory_targets(settings: Settings, run: str, apps: list[str] | None) -> list[str]:
    """The shards to build: ``apps`` (each must have been explored in ``run``), default every explored
    app; with ``memory.per_app: false`` the one global shard. ``ConfigError`` for an unknown app."""
    if not settings.memory.per_app:
        return [ALL_APPS]
    explored = MemoryRepo(store_for(settings.data_dir)).apps(run)
    unknown = [a for a in apps or [] if a not in explored and a != ALL_APPS]
    if unknown:
        raise ConfigError(
            f"app(s) {', '.join(unknown)} not explored in run {run!r}; explored: {', '.join(explored) or 'none'}"
        )
    return list(apps or explored)


@flow(
    name="memory",
    flow_run_name=flow_run_namer("memory"),
    task_runner=ThreadPoolTaskRunner(max_workers=4),
    log_prints=True,
)
def memory_flow(
    run: str,
    apps: list[str] | None = None,
    config: dict[str, Any] | None = None,
    seed: int | None = None,
    reannotate: bool = False,
) -> dict[str, Any]:
    """Build the global environment memory of ``run`` for ``apps`` (default: every explored app; with
    ``memory.per_app: false`` one global shard ``*`` over the whole run). ``seed`` as in the explore
    flow: the run keeps its own. A done shard whose inputs are unchanged is skipped; screens annotated
    by another producer than the configured annotator are re-annotated; ``reannotate`` redoes every
    shard and every screen, past the response cache."""
    settings = flow_settings(config)
    configure_process(settings)
    settings = run_settings(settings, run, seed, must_exist=True)
    tag_flow_run(run, STAGE)
    store = store_for(settings.data_dir)
    runs = RunRepo(store)
    # Global dedup (memory.per_app: false) compares screens across apps, so it is one shard.
    targets = memory_targets(settings, run, apps)
    seen = {r["app"]: int(r["observations"]) for r in ExplorationRepo(store).app_summary(run)}
    asked = {
        app: memory_params(settings, sum(seen.values()) if app == ALL_APPS else seen.get(app, 0))
        for app in targets
    }
    plan = plan_shards(runs, run, STAGE, asked, honour_asked, redo=reannotate)
    open_shards(runs, plan)
    get_run_logger().info(
        f"memory run {run}: {len(targets)} app(s), {len(plan.skipped)} done earlier; annotator "
        f"{settings.models.annotator.model}, embeddings {settings.memory.embedding_model}"
    )
    task = with_retries(memory_app_task, settings.orchestration)
    futures = {}
    for w in plan.todo:
        with shard_tags(run, STAGE, w.app):
            futures[w.app] = task.submit(run, w.app, w.shard_id, settings, reannotate)
    summary = collect(STAGE, run, futures, list(plan.skipped))
    rows = []
    for app in targets:
        r = summary.done.get(app, {})
        rows.append(
            {
                "app": app,
                "status": "failed" if app in summary.failed else "done",
                "observations": r.get("observations", ""),
                "screens (clusters)": r.get("screens", ""),
                "true states": r.get("true_states", ""),
                "purity": _fmt(r.get("purity")),
                "ARI": _fmt(r.get("ari")),
                "functionalities": r.get("functionalities", ""),
                "re-annotated": r.get("reannotated", ""),
                "failures": summary.failed.get(app, "")[:200],
            }
        )
    publish_table(STAGE, run, rows, store)
    return finish(summary.as_dict())


def _fmt(value: float | None) -> str:
    return "" if value is None else f"{value:.3f}"
