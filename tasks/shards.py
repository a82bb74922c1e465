"""Shard bookkeeping around one task attempt: running → done, or failed with the error."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from prefect.context import get_run_context

from openmobile_core.store import Store
from openmobile_core.store.runs import RunRepo


def _run_ids() -> tuple[str | None, str | None]:
    try:
        ctx = get_run_context()
    except Exception:
        return None, None
    task_run = getattr(ctx, "task_run", None)
    if task_run is None:
        return None, None
    return str(task_run.flow_run_id) if task_run.flow_run_id else None, str(task_run.id)


@contextlib.contextmanager
def shard_attempt(store: Store, shard_id: str) -> Iterator[None]:
    runs = RunRepo(store)
    flow_run_id, task_run_id = _run_ids()
    runs.mark_running(shard_id, flow_run_id=flow_run_id, task_run_id=task_run_id)
    try:
        yield
    except BaseException as exc:
        runs.mark_failed(shard_id, f"{type(exc).__name__}: {exc}")
        raise
    runs.mark_done(shard_id)
