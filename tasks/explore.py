"""Prefect task: explore one app's sessions on a leased device (one shard)."""

from __future__ import annotations

from dataclasses import asdict

from prefect import task
from prefect.cache_policies import NO_CACHE

from openmobile_core.config import Settings
from openmobile_core.device.pool import app_labels
from openmobile_core.explore.shard import explore_app
from tasks.devices import leased_device
from tasks.runtime import store_for, text_source_for
from tasks.shards import shard_attempt


@task(name="explore-app", cache_policy=NO_CACHE, task_run_name="explore:{app}")
def explore_app_task(run_id: str, app: str, shard_id: str, sessions: int, settings: Settings) -> dict:
    store = store_for(settings.data_dir)
    labels = app_labels(settings.devices.spec, settings.devices, [app])
    with shard_attempt(store, shard_id), leased_device(settings) as device:
        result = explore_app(
            store,
            device,
            run_id=run_id,
            app=app,
            session_indices=range(sessions),
            run_seed=settings.seed,
            cfg=settings.explore,
            text=text_source_for(settings, run_id, shard_id, app_names=labels),
            stable_timeout=settings.devices.stable_timeout,
            shard_id=shard_id,
        )
    return asdict(result)
