"""Retry policy shared by all tasks: retry only errors that say they are transient."""

from __future__ import annotations

from typing import Any

from openmobile_core.errors import is_transient


def retry_if_transient(task: Any, task_run: Any, state: Any) -> bool:
    """Prefect ``retry_condition_fn``: a permanent error (bad input, bad config) is not retried."""
    try:
        state.result()
    except Exception as exc:  # the failed state re-raises the task's exception
        return is_transient(exc)
    return False
