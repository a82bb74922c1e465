"""Prefect task: run one device shard on another host through the shard deployment, and ingest what
it left in shared storage into this flow's store (the store's one writer)."""

from __future__ import annotations

from typing import Any

from prefect import task
from prefect.cache_policies import NO_CACHE
from prefect.deployments import run_deployment
from prefect.runtime import task_run

from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError, OpenMobileError
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.shard_files import (
    INPUT,
    MANIFEST,
    OUTPUT_TABLES,
    Manifest,
    explore_inputs,
    ingest_shard_files,
    rollout_inputs,
    shard_folder,
    stage_family,
    write_shard_files,
)
from openmobile_core.store.shared import SharedStorage
from tasks.runtime import store_for
from tasks.shards import shard_attempt

# Seconds between polls of the shard's flow run (a shard takes seconds to minutes).
POLL_SECONDS = 1.0


class RemoteShardError(OpenMobileError):
    """The shard's flow run on a device host did not complete; ``transient`` as its error said (a
    crashed flow run, or one whose error left no record, counts as transient: the host went away)."""


def _task_run_name() -> str:
    params = task_run.parameters or {}
    return f"{stage_family(str(params.get('stage', '')))}:{params.get('name', '')}"


@task(name="remote-shard", cache_policy=NO_CACHE, task_run_name=_task_run_name)
def remote_shard_task(
    run_id: str,
    stage: str,
    name: str,
    app: str,
    shard_id: str,
    params: dict[str, Any],
    settings: Settings,
    tags: list[str],
    redo: bool = False,
) -> dict[str, Any]:
    """Write the shard's inputs to shared storage, run the shard deployment and wait for it, ingest its
    outputs (also those of a failed attempt: the sessions or episodes it completed), then raise when
    it did not complete. ``settings`` are the shard's own (its params applied); ``tags`` go on the
    shard's flow run (the run, stage and app tags of the task run)."""
    deployment = settings.orchestration.shard_deployment
    if not deployment:
        raise ConfigError("orchestration.shard_deployment is not set: shards run in the flow's process")
    family = stage_family(stage)
    store = store_for(settings.data_dir)
    storage = SharedStorage(settings.shared_url)
    with shard_attempt(store, shard_id):
        shard = RunRepo(store).shard(shard_id)
        attempt = shard.attempts if shard is not None else 1
        folder = shard_folder(run_id, shard_id, attempt)
        storage.remove_tree(folder)  # a leftover of an attempt number reused after a crash
        if family == "explore":
            inputs = explore_inputs(run_id, app, shard_id)
        else:
            rollout = settings.rollout
            inputs = rollout_inputs(
                run_id, list(params["task_ids"]), rollout.strategy, rollout.round, shard_id
            )
        header = Manifest(run_id, stage, shard_id, name, attempt, host="", kind="input", status="done",
                          tables={}, blobs={})  # fmt: skip
        write_shard_files(store, storage, f"{folder}/{INPUT}", inputs, header)
        flow_run = run_deployment(
            name=deployment,
            parameters={
                "run": run_id,
                "stage": stage,
                "name": name,
                "shard_id": shard_id,
                "folder": folder,
                "params": params,
                "config": settings.model_dump(mode="json"),
                "shared_url": settings.shared_url,
                "redo": redo,
            },
            flow_run_name=f"{run_id}-{stage}-{name}",  # as flows.shard names itself
            tags=list(tags),
            as_subflow=True,
            poll_interval=POLL_SECONDS,
        )
        state = flow_run.state
        manifest = None
        if storage.exists(f"{folder}/{MANIFEST}"):
            manifest = ingest_shard_files(store, storage, folder, allowed=OUTPUT_TABLES[family]).manifest
        completed = state is not None and state.is_completed()
        if not completed or manifest is None or manifest.status != "done":
            raise _failure(flow_run.name, state, manifest, storage.url_of(folder))
        return {
            "host": manifest.host,
            "flow_run": flow_run.name,
            "flow_run_id": str(flow_run.id),
            "rows": manifest.rows,
            "blobs": len(manifest.blobs),
            "output": storage.url_of(folder),
        }


def _failure(flow_run: str, state: Any, manifest: Manifest | None, where: str) -> RemoteShardError:
    """The error of a shard flow run that did not complete: its own error when it recorded one."""
    state_name = state.name if state is not None else "unknown"
    host = f" on {manifest.host}" if manifest is not None and manifest.host else ""
    if manifest is not None and manifest.error:
        err = manifest.error
        return RemoteShardError(
            f"shard flow run {flow_run}{host} ended {state_name}: {err.get('type')}: {err.get('message')}",
            transient=bool(err.get("transient")),
        )
    if manifest is None:
        detail = f"it left no manifest at {where}"
    else:
        detail = f"its manifest at {where} says {manifest.status}"
    message = state.message if state is not None and state.message else ""
    crashed = state is None or state.is_crashed() or (state.is_completed() and manifest is None)
    return RemoteShardError(
        f"shard flow run {flow_run}{host} ended {state_name} ({message}); {detail}", transient=crashed
    )
