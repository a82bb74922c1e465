"""Exploration rows as the store takes them, for tests that write a walk by hand."""

from __future__ import annotations

from typing import Any

from openmobile_core.store.ids import stable_id


def observation_row(run: str, session: str, app: str, step: int, sha: str, **extra: Any) -> dict[str, Any]:
    """Step ``step``'s observation of session ``session`` (its id derived as exploration does)."""
    return {
        "id": stable_id("obs", session, step),
        "run_id": run,
        "session_id": session,
        "app": app,
        "step": step,
        "screenshot_sha": sha,
        **extra,
    }


def transition_row(
    run: str, session: str, app: str, step: int, action_type: str, **extra: Any
) -> dict[str, Any]:
    """The transition that led from step ``step - 1``'s observation to step ``step``'s."""
    return {
        "id": stable_id("tr", session, step),
        "run_id": run,
        "session_id": session,
        "app": app,
        "step": step - 1,
        "from_observation_id": stable_id("obs", session, step - 1),
        "to_observation_id": stable_id("obs", session, step),
        "action_type": action_type,
        **extra,
    }
