"""The synthesize flow: one task run per app shard (generation → goals → scoring → filter).

A synthesize shard's params are what its tasks depend on: the strategy, its source budget, the
synthesis and retrieval config, the generator, judge and goal models, and the size of the app's
memory. A done shard with the same params is skipped (the rule every flow shares); any change runs
it again, and every step inside is idempotent, so only new sources and unscored tasks cost a call.
"""

from __future__ import annotations

from typing import Any

from prefect import flow, get_run_logger
from prefect.task_runners import ThreadPoolTaskRunner

from flows.entry import configure_process, flow_settings, run_settings
from flows.naming import flow_run_namer, shard_tags, tag_flow_run
from flows.sharding import collect, finish, honour_asked, open_shards, plan_shards, publish_table
from openmobile_core.config import ROLES, Settings
from openmobile_core.errors import ConfigError
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.synthesis.candidates import split_budget
from openmobile_core.synthesis.filter import load_task_file, task_file_digest
from tasks.retry import with_retries
from tasks.runtime import store_for
from tasks.synthesize import synthesize_app_task

STAGE = "synthesize"
MODEL_ROLES = tuple(r for r in ("generator", "judge", "goal") if r in ROLES)


def memory_apps(settings: Settings, run: str) -> dict[str, int]:
    """App → annotated functionalities, for the apps of ``run`` whose memory is built."""
    repo = MemoryRepo(store_for(settings.data_dir))
    counts: dict[str, int] = {}
    for f in repo.functionalities(run):
        counts[f.app] = counts.get(f.app, 0) + 1
    return dict(sorted(counts.items()))


def synthesis_settings(
    settings: Settings, strategy: str | None = None, max_screens: int | None = None
) -> Settings:
    """``settings`` with the flags applied (``ConfigError`` for an unknown strategy or a bad number)."""
    return settings.with_overrides(
        {"synthesis.strategy": strategy, "synthesis.max_screens_per_app": max_screens}
    )


def synthesize_targets(settings: Settings, run: str, apps: list[str] | None) -> list[str]:
    """The shards to run: ``apps`` (each must have a memory in ``run``), default every app with one.
    ``ConfigError`` for a run without memory, an unknown app or an unreadable task file."""
    if settings.synthesis.dedup_against_file:
        load_task_file(settings.synthesis.dedup_against_file)  # a missing or malformed file fails here
    built = memory_apps(settings, run)
    if not built:
        raise ConfigError(f"run {run!r} has no memory yet: run `openmobile memory --run {run}` first")
    unknown = [a for a in apps or [] if a not in built]
    if unknown:
        raise ConfigError(
            f"app(s) {', '.join(unknown)} have no memory in run {run!r}; with memory: {', '.join(built)}"
        )
    return list(apps or built)


def synthesize_params(settings: Settings, budget: int, functionalities: int) -> dict[str, Any]:
    return {
        "strategy": settings.synthesis.strategy,
        "budget": budget,
        "functionalities": functionalities,
        "synthesis": settings.synthesis.model_dump(mode="json"),
        # A task file's content, not only its path, decides what is a duplicate.
        "dedup_file": task_file_digest(settings.synthesis.dedup_against_file)
        if settings.synthesis.dedup_against_file
        else None,
        "memory": settings.memory.model_dump(mode="json"),
        "models": {r: settings.models.role(r).model_dump(mode="json") for r in MODEL_ROLES},
    }


@flow(
    name="synthesize",
    flow_run_name=flow_run_namer("synthesize"),
    task_runner=ThreadPoolTaskRunner(max_workers=4),
    log_prints=True,
)
def synthesize_flow(
    run: str,
    apps: list[str] | None = None,
    config: dict[str, Any] | None = None,
    seed: int | None = None,
    strategy: str | None = None,
    max_screens: int | None = None,
    budgets: dict[str, int] | None = None,
) -> dict[str, Any]:
    """Synthesize tasks for ``run`` from its memory, one shard per app (default: every app with a
    memory). ``strategy`` and ``max_screens`` override ``synthesis.strategy`` and
    ``synthesis.max_screens_per_app``; ``budgets`` (app → sources, what a rerun passes) overrides
    the split of the per-app and per-run caps."""
    settings = synthesis_settings(flow_settings(config), strategy, max_screens)
    configure_process(settings)
    settings = run_settings(settings, run, seed, must_exist=True)
    tag_flow_run(run, STAGE)
    store = store_for(settings.data_dir)
    runs = RunRepo(store)
    targets = synthesize_targets(settings, run, apps)
    built = memory_apps(settings, run)
    cfg = settings.synthesis
    # The run's cap is shared over every app with a memory, so --apps does not change an app's share.
    split = split_budget(list(built), cfg.max_screens_per_app, cfg.max_screens_per_run)
    split.update(budgets or {})
    asked = {app: synthesize_params(settings, split[app], built[app]) for app in targets}
    plan = plan_shards(runs, run, STAGE, asked, honour_asked)
    open_shards(runs, plan)
    get_run_logger().info(
        f"synthesize run {run}: {len(targets)} app(s), {len(plan.skipped)} done earlier; strategy "
        f"{cfg.strategy}, generator {settings.models.generator.model}, judge {settings.models.judge.model}"
    )
    task = with_retries(synthesize_app_task, settings.orchestration)
    futures = {}
    for w in plan.todo:
        with shard_tags(run, STAGE, w.app):
            futures[w.app] = task.submit(
                run, w.app, w.shard_id, settings, cfg.strategy, int(w.params["budget"])
            )
    summary = collect(STAGE, run, futures, list(plan.skipped))
    rows = [_row(app, summary.done.get(app), summary.failed.get(app)) for app in targets]
    publish_table(STAGE, run, rows, store)
    return finish({**summary.as_dict(), "strategy": cfg.strategy})


def _row(app: str, result: dict[str, Any] | None, error: str | None) -> dict[str, Any]:
    """One app's artifact row: generated, accepted, accept rate, score histogram, three examples."""
    r = result or {}
    rate = r.get("accept_rate")
    examples = list(r.get("examples", ()))
    return {
        "app": app,
        "status": "failed" if error else ("done" if result else "done earlier"),
        "strategy": r.get("strategy", ""),
        "generated": r.get("generated", ""),
        "accepted": r.get("accepted", ""),
        "accept rate": "" if rate is None else f"{rate:.0%}",
        "score histogram": " ".join(
            f"{k}:{v}" for k, v in sorted(r.get("histogram", {}).items(), key=lambda kv: int(kv[0]))
        ),
        "filtered": ", ".join(f"{k} {v}" for k, v in r.get("reasons", {}).items()),
        **{f"example {i + 1}": examples[i] if i < len(examples) else "" for i in range(3)},
        "failures": (error or "")[:200],
    }
