"""Prefect task: build one app's memory (dedup → annotate → embed → index), one shard."""

from __future__ import annotations

from prefect import task
from prefect.cache_policies import NO_CACHE
from prefect.runtime import task_run

from openmobile_core.config import Settings
from openmobile_core.device.pool import app_labels
from openmobile_core.memory.stage import build_app_memory
from openmobile_core.store.memory import MemoryRepo
from tasks.runtime import client_for, embedder_for, store_for
from tasks.shards import shard_attempt


@task(name="memory-app", cache_policy=NO_CACHE, task_run_name="memory:{app}")
def memory_app_task(
    run_id: str, app: str, shard_id: str, settings: Settings, reannotate: bool = False
) -> dict:
    store = store_for(settings.data_dir)
    first_attempt = task_run.run_count <= 1
    with shard_attempt(store, shard_id):
        result = build_app_memory(
            store,
            client_for(settings).bind(run_id=run_id, shard_id=shard_id),
            embedder_for(settings),
            run_id=run_id,
            app=app,
            config=settings.memory,
            app_labels=app_labels(settings.devices.spec, settings.devices, MemoryRepo(store).apps(run_id)),
            # A retry re-annotates what failed transiently; the rejected and the invalid wait for
            # the next run (``memory --reannotate`` or a rerun), instead of being paid for again.
            reannotate=reannotate and first_attempt,
            retry_permanent=first_attempt,
        )
    return result.as_dict()
