"""Fan a stage's shards out as task runs, report progress and a per-shard table to the Prefect UI."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from prefect.artifacts import create_progress_artifact, create_table_artifact, update_progress_artifact
from prefect.futures import PrefectFuture, as_completed


@dataclass
class StageSummary:
    stage: str
    run: str
    done: dict[str, Any] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {
            "stage": self.stage,
            "run": self.run,
            "done": self.done,
            "failed": self.failed,
            "skipped": self.skipped,
        }


def artifact_key(*parts: str) -> str:
    """Prefect artifact keys allow lowercase letters, digits and dashes only."""
    return re.sub(r"[^a-z0-9-]+", "-", "-".join(parts).lower()).strip("-")


def collect(stage: str, run: str, futures: dict[str, PrefectFuture], skipped: list[str]) -> StageSummary:
    """Wait for every shard, updating a progress artifact as each finishes; never raise for a failed
    shard (its status is in the store and in the summary)."""
    summary = StageSummary(stage, run, skipped=list(skipped))
    total = len(futures) or 1
    progress_id = create_progress_artifact(
        progress=0.0,
        key=artifact_key(stage, run, "progress"),
        description=f"{stage} shards finished for run {run}",
    )
    by_future = {f: name for name, f in futures.items()}
    for i, future in enumerate(as_completed(list(futures.values())), start=1):
        name = by_future[future]
        try:
            summary.done[name] = future.result()
        except Exception as exc:
            summary.failed[name] = f"{type(exc).__name__}: {exc}"
        update_progress_artifact(progress_id, progress=100.0 * i / total)
    return summary


def publish_table(stage: str, run: str, rows: list[dict[str, Any]]) -> None:
    if rows:
        create_table_artifact(
            table=rows,
            key=artifact_key(stage, run, "apps"),
            description=f"{stage}: one row per app for run {run}",
        )
