"""Retry policy shared by all tasks: how often and how long to wait, from the orchestration config,
and retry only errors that say they are transient."""

from __future__ import annotations

from typing import Any, TypeVar

from prefect import Task

from openmobile_core.config import OrchestrationConfig
from openmobile_core.errors import is_transient

T = TypeVar("T", bound=Task)


def retry_if_transient(task: Any, task_run: Any, state: Any) -> bool:
    """Prefect ``retry_condition_fn``: a permanent error (bad input, bad config) is not retried."""
    try:
        state.result()
    except Exception as exc:  # the failed state re-raises the task's exception
        return is_transient(exc)
    return False


def retry_options(orchestration: OrchestrationConfig) -> dict[str, Any]:
    """Prefect task options: ``retries`` attempts after the first, backoff ``retry_delay · 2^n``
    seconds, and only for transient errors."""
    return {
        "retries": orchestration.retries,
        "retry_delay_seconds": [
            orchestration.retry_delay * 2**i for i in range(max(1, orchestration.retries))
        ],
        "retry_condition_fn": retry_if_transient,
    }


def with_retries(task: T, orchestration: OrchestrationConfig) -> T:
    """``task`` with the retry options of ``orchestration`` (what every flow submits)."""
    return task.with_options(**retry_options(orchestration))
