"""Prefect task: synthesize one app's tasks (generation → goals → scoring → filter), one shard."""

from __future__ import annotations

from prefect import task
from prefect.cache_policies import NO_CACHE
from prefect.runtime import task_run

from openmobile_core.config import Settings
from openmobile_core.device.pool import app_labels, parse_spec
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.synthesis.goals import resolve_goal
from openmobile_core.synthesis.stage import synthesize_app
from tasks.runtime import client_for, embedder_for, store_for
from tasks.shards import shard_attempt


@task(name="synthesize-app", cache_policy=NO_CACHE, task_run_name="synthesize:{app}")
def synthesize_app_task(
    run_id: str, app: str, shard_id: str, settings: Settings, strategy: str, budget: int
) -> dict:
    store = store_for(settings.data_dir)
    labels = app_labels(settings.devices.spec, settings.devices, MemoryRepo(store).apps(run_id))
    with shard_attempt(store, shard_id):
        result = synthesize_app(
            store,
            client_for(settings).bind(run_id=run_id, shard_id=shard_id),
            embedder_for(settings),
            resolve_goal,
            run_id=run_id,
            app=app,
            app_label=labels.get(app, app),
            strategy=strategy,  # type: ignore[arg-type]
            config=settings.synthesis,
            memory=settings.memory,
            run_seed=settings.seed,
            budget=budget,
            # Only the simulated phone can check a goal; on real devices rollout falls back to the judge.
            verifiable=parse_spec(settings.devices.spec).kind == "sim",
            # A retry redoes what failed transiently; rejected and invalid replies wait for the next run.
            retry_permanent=task_run.run_count <= 1,
        )
    return result.as_dict()
