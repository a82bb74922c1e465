"""The shard flow: one device shard (explore or rollout) on the host whose worker picked it up, against
a scratch store, its outputs left in shared storage for the flow that owns the store to ingest.

What the ``shard`` deployment runs on the work pool of device hosts (one process worker per emulator
host). It runs with the parent's settings but this host's ``devices`` section and data dir (the host
configuration, ``OPENMOBILE_CONFIG``): a fresh DuckDB scratch store per attempt under
``<host data_dir>/scratch/``, loaded with the shard's input rows, then the same task the parent would
have run in its own process. Every row of the stage's output tables (and the blobs they name) goes to
``<shared_url>/<run>/<shard_id>/<attempt>/`` with the manifest last, also when the shard failed (what
it completed, and its error), so a retry resumes where it stopped as a local shard does.
"""

from __future__ import annotations

import shutil
import socket
from pathlib import Path
from typing import Any

from prefect import flow, get_run_logger
from prefect.runtime import flow_run

from flows.entry import configure_process, flow_settings
from flows.naming import add_flow_run_tags
from openmobile_core.config import Settings
from openmobile_core.errors import is_transient
from openmobile_core.store.shard_files import (
    INPUT,
    INPUT_TABLES,
    OUTPUT_TABLES,
    Manifest,
    all_rows,
    ingest_shard_files,
    stage_family,
    write_shard_files,
)
from openmobile_core.store.shared import SharedStorage
from tasks.explore import explore_app_task
from tasks.rollout import rollout_shard_task
from tasks.runtime import release_store, store_for


def host_name(settings: Settings) -> str:
    """This host's name: ``orchestration.host``, else the hostname."""
    return settings.orchestration.host or socket.gethostname()


def host_tag(name: str) -> str:
    return f"host:{name}"


def on_host(parent: Settings, host: Settings, scratch: Path) -> Settings:
    """The parent's settings with this host's devices, its name, and the scratch store as data dir."""
    orchestration = parent.orchestration.model_copy(update={"host": host_name(host)})
    return parent.model_copy(
        update={"data_dir": scratch, "devices": host.devices, "orchestration": orchestration}
    )


def shard_run_name(run: str, stage: str, name: str) -> str:
    """``<run>-<stage>-<name>``: what the parent names the flow run of one shard."""
    return f"{run}-{stage}-{name}"


def _flow_run_name() -> str:
    p = flow_run.parameters or {}
    return shard_run_name(str(p.get("run", "")), str(p.get("stage", "")), str(p.get("name", "")))


@flow(name="shard", flow_run_name=_flow_run_name, log_prints=True)
def shard_flow(
    run: str,
    stage: str,
    name: str,
    shard_id: str,
    folder: str,
    params: dict[str, Any],
    config: dict[str, Any],
    shared_url: str,
    redo: bool = False,
) -> dict[str, Any]:
    """Run shard ``name`` (``shard_id``) of ``stage`` for ``run`` with its recorded ``params``:
    inputs from ``<shared_url>/<folder>/input``, outputs to ``<shared_url>/<folder>``. ``config`` is
    the parent's settings (the shard's own params applied). Returns the manifest's URL, this host's
    name and the row counts; raises the shard's error after its outputs are written."""
    family = stage_family(stage)
    host = flow_settings(None)
    me = host_name(host)
    add_flow_run_tags(host_tag(me))
    attempt = int(folder.rstrip("/").rsplit("/", 1)[-1])
    scratch = Path(host.data_dir).resolve() / "scratch" / f"{shard_id}-{attempt:04d}"
    shutil.rmtree(scratch, ignore_errors=True)  # a fresh store per attempt: its inputs say all it knows
    settings = on_host(Settings.model_validate(config), host, scratch)
    configure_process(settings)
    storage = SharedStorage(shared_url)
    log = get_run_logger()
    log.info(f"{stage} shard {name} of run {run} on host {me} ({settings.devices.spec}), scratch {scratch}")
    try:
        store = store_for(scratch)
        given = ingest_shard_files(
            store, storage, f"{folder}/{INPUT}", allowed=INPUT_TABLES[family], mark=False
        )
        error: dict[str, Any] | None = None
        failure: BaseException | None = None
        try:
            result = _run(family, run, name, shard_id, params, settings, redo)
        except Exception as exc:  # written into the manifest, then raised: the flow run ends Failed
            error = {"type": type(exc).__name__, "message": str(exc)[:2000], "transient": is_transient(exc)}
            failure, result = exc, {}
        header = Manifest(run, stage, shard_id, name, attempt, host=me, kind="output",
                          status="failed" if error else "done", tables={}, blobs={}, error=error,
                          flow_run_id=str(flow_run.id) if flow_run.id else None)  # fmt: skip
        manifest = write_shard_files(
            store, storage, folder, all_rows(OUTPUT_TABLES[family]), header, skip_blobs=given.manifest.blobs
        )
    finally:
        release_store(scratch)
        shutil.rmtree(scratch, ignore_errors=True)
    log.info(
        f"{stage} shard {name}: {manifest.rows} rows, {len(manifest.blobs)} blobs to {storage.url_of(folder)}"
    )
    if failure is not None:
        raise failure
    return {
        "manifest": storage.url_of(f"{folder}/manifest.json"),
        "host": me,
        "rows": manifest.rows,
        **result,
    }


def _run(
    family: str, run: str, name: str, shard_id: str, params: dict[str, Any], settings: Settings, redo: bool
) -> dict[str, Any]:
    """The task the parent would have run in its own process (a task run of this flow run here)."""
    app = name.partition(":")[0]
    if family == "explore":
        return explore_app_task(run, app, shard_id, settings.explore.sessions_per_app, settings)
    return rollout_shard_task(run, name, app, shard_id, list(params["task_ids"]), settings, redo)
