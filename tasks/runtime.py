"""Process-wide resources the tasks share: one store per data dir, one device pool per spec.

Prefect tasks take ids, paths and frozen configs; the live objects those name are looked up here,
so that every task thread of the flow process uses the one DuckDB connection and the one pool.
"""

from __future__ import annotations

import contextlib
import os
import socket
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path

from prefect.concurrency.asyncio import ConcurrencySlotAcquisitionError
from prefect.concurrency.sync import concurrency

from openmobile_core.config import DevicesConfig, OrchestrationConfig, Settings
from openmobile_core.device.pool import DevicePool
from openmobile_core.errors import ConfigError
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.embeddings import litellm_embed_fn
from openmobile_core.llm.keys import ApiKey, resolve_api_keys
from openmobile_core.llm.prompts.text_input import TextInputPrompt
from openmobile_core.llm.retry import RetryPolicy
from openmobile_core.memory.embed import LITELLM_PREFIX, Embedder, make_embedder
from openmobile_core.store import Store

_lock = threading.Lock()
_stores: dict[Path, Store] = {}
_pools: dict[tuple[str, int, str], DevicePool] = {}
_clients: dict[tuple[Path, str, bool], ModelClient] = {}
_embedders: dict[tuple[str, int], Embedder] = {}


def store_for(data_dir: Path | str) -> Store:
    key = Path(data_dir).resolve()
    with _lock:
        store = _stores.get(key)
        if store is None:
            store = Store(key)
            _stores[key] = store
        return store


def pool_for(devices: DevicesConfig, seed: int) -> DevicePool:
    key = (devices.spec, seed, devices.model_dump_json())
    with _lock:
        pool = _pools.get(key)
        if pool is None:
            pool = DevicePool(devices.spec, devices, seed=seed)
            _pools[key] = pool
        return pool


def host_name(orchestration: OrchestrationConfig) -> str:
    """This host's name in concurrency limits: ``orchestration.host``, default the hostname."""
    return orchestration.host or socket.gethostname()


@contextlib.contextmanager
def global_slot(name: str, timeout: float | None = None) -> Iterator[None]:
    """One slot of the Prefect global concurrency limit ``name``, strict: a limit missing on the
    server is a ``ConfigError`` naming the fix, never a silent unbounded run."""
    with contextlib.ExitStack() as stack:
        try:
            stack.enter_context(concurrency(name, occupy=1, timeout_seconds=timeout, strict=True))
        except ConcurrencySlotAcquisitionError as exc:
            raise ConfigError(
                f"global concurrency limit {name!r} is missing on the Prefect server ({exc}); "
                "`openmobile deploy` creates it (or turn orchestration.global_concurrency off)"
            ) from exc
        yield


def client_for(settings: Settings) -> ModelClient:
    """One model client per data dir and model configuration; keys come from the environment here,
    at the entry of the flow process, and nowhere else. With ``orchestration.global_concurrency``
    each real model request also holds a slot of its endpoint's ``model-<slug>`` limit."""
    store = store_for(settings.data_dir)
    shared = settings.orchestration.global_concurrency
    key = (Path(settings.data_dir).resolve(), settings.models.model_dump_json(), shared)
    with _lock:
        client = _clients.get(key)
        if client is None:
            client = ModelClient(
                settings.models,
                store=store,
                api_keys=resolve_api_keys(settings.models, os.environ),
                retry=RetryPolicy(**settings.models.retry.model_dump()),
                seed=settings.seed,
                slot=global_slot if shared else None,
            )
            _clients[key] = client
        return client


def text_source_for(
    settings: Settings,
    run_id: str | None = None,
    shard_id: str | None = None,
    app_names: Mapping[str, str] | None = None,
) -> RoleTextSource:
    """Text for input fields from the ``text_input`` role; ``app_names`` (package → label, from the
    pool) name the app in the request."""
    client = client_for(settings).bind(run_id=run_id, shard_id=shard_id)
    prompt = TextInputPrompt()
    return RoleTextSource(lambda request: client.run(prompt, request).text, app_names=dict(app_names or {}))


def embedder_for(settings: Settings) -> Embedder:
    """One embedding model per process (loading MiniLM takes seconds; its weights stay shared)."""
    key = (settings.memory.embedding_model, settings.memory.embedding_batch_size)
    with _lock:
        embedder = _embedders.get(key)
        if embedder is None:
            embedder = make_embedder(
                settings.memory.embedding_model,
                batch_size=settings.memory.embedding_batch_size,
                litellm_embed=_litellm_embed(settings),
            )
            _embedders[key] = embedder
        return embedder


def _litellm_embed(settings: Settings):
    memory = settings.memory
    if not memory.embedding_model.startswith(LITELLM_PREFIX):
        return None
    key = None
    if memory.embedding_api_key_env:
        value = os.environ.get(memory.embedding_api_key_env, "").strip()
        if not value:
            raise ConfigError(
                f"memory.embedding_api_key_env names {memory.embedding_api_key_env}, which is not set"
            )
        key = ApiKey(memory.embedding_api_key_env, value)
    return litellm_embed_fn(
        memory.embedding_model[len(LITELLM_PREFIX) :], api_base=memory.embedding_api_base, api_key=key
    )


def release_store(data_dir: Path | str) -> None:
    """Close and forget the store of ``data_dir`` and its model clients (a shard's scratch store,
    removed once its files are in shared storage)."""
    key = Path(data_dir).resolve()
    with _lock:
        store = _stores.pop(key, None)
        for client_key in [k for k in _clients if k[0] == key]:
            del _clients[client_key]
    if store is not None:
        store.close()


def close_all() -> None:
    """Close pools and stores (end of a CLI process, or between tests)."""
    with _lock:
        for pool in _pools.values():
            pool.close()
        for store in _stores.values():
            store.close()
        _pools.clear()
        _stores.clear()
        _clients.clear()
