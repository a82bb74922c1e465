"""Prefect task: roll out one shard (an app's accepted tasks, or a slice of them) on a leased device."""

from __future__ import annotations

from prefect import task
from prefect.cache_policies import NO_CACHE

from openmobile_core.config import Settings
from openmobile_core.device.pool import app_labels
from tasks.devices import leased_device
from tasks.runtime import client_for, store_for
from tasks.shards import shard_attempt


@task(name="rollout-shard", cache_policy=NO_CACHE, task_run_name="rollout:{name}")
def rollout_shard_task(
    run_id: str,
    name: str,
    app: str,
    shard_id: str,
    task_ids: list[str],
    settings: Settings,
    redo: bool = False,
) -> dict:
    # Imported when a shard runs, not when the flow is planned: the stage brings the offline backend,
    # which loads the simulated phone, and planning for an adb pool must not (test_orchestration).
    from openmobile_core.rollout.stage import rollout_tasks

    store = store_for(settings.data_dir)
    labels = app_labels(settings.devices.spec, settings.devices, [app])
    with shard_attempt(store, shard_id), leased_device(settings) as device:
        result = rollout_tasks(
            store,
            client_for(settings).bind(run_id=run_id, shard_id=shard_id),
            device,
            run_id=run_id,
            app=app,
            app_label=labels.get(app, app),
            task_ids=list(task_ids),
            config=settings.rollout,
            stable_timeout=settings.devices.stable_timeout,
            shard_id=shard_id,
            redo=redo,
        )
    return result.as_dict()
