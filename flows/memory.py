"""The memory flow: one task run per app shard (dedup → annotate → embed → index)."""

from __future__ import annotations

from typing import Any

from prefect import flow
from prefect.task_runners import ThreadPoolTaskRunner

from flows.sharding import collect, publish_table
from openmobile_core.config import Settings
from openmobile_core.memory.build import ALL_APPS
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.runs import RunRepo
from tasks.memory import memory_app_task
from tasks.runtime import store_for

STAGE = "memory"


@flow(name="memory", task_runner=ThreadPoolTaskRunner(max_workers=4), log_prints=True)
def memory_flow(
    run: str,
    apps: list[str] | None = None,
    config: dict[str, Any] | None = None,
    reannotate: bool = False,
) -> dict[str, Any]:
    """Build the global environment memory of ``run`` for ``apps`` (default: every explored app; with
    ``memory.per_app: false`` one global shard ``*`` over the whole run).

    Every step is idempotent, so the flow always runs every shard: a rerun re-reads cached hashes,
    makes no model call for screens annotated by the configured annotator and adds no rows; screens
    annotated by another producer are re-annotated. ``reannotate`` redoes every screen, past the
    response cache."""
    settings = Settings.model_validate(config or {})
    store = store_for(settings.data_dir)
    runs = RunRepo(store)
    if runs.get_run(run) is None:
        raise ValueError(f"no run {run!r} in {settings.data_dir}: explore it first")
    # Global dedup (memory.per_app: false) compares screens across apps, so it is one shard.
    targets = (apps or MemoryRepo(store).apps(run)) if settings.memory.per_app else [ALL_APPS]
    print(
        f"memory run {run}: {len(targets)} app(s); annotator {settings.models.annotator.model}, "
        f"embeddings {settings.memory.embedding_model}"
    )
    futures = {}
    for app in targets:
        shard = runs.ensure_shard(run, STAGE, app, params={})
        futures[app] = memory_app_task.with_options(
            retries=settings.orchestration.retries,
            retry_delay_seconds=[
                settings.orchestration.retry_delay * 2**i
                for i in range(max(1, settings.orchestration.retries))
            ],
        ).submit(run, app, shard, settings, reannotate)
    summary = collect(STAGE, run, futures, [])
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
    publish_table(STAGE, run, rows)
    return summary.as_dict()


def _fmt(value: float | None) -> str:
    return "" if value is None else f"{value:.3f}"
