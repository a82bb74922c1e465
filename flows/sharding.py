"""Plan a stage's shards (the one skip-done rule), fan them out as task runs, report progress and a
per-shard table to the Prefect UI."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from prefect.artifacts import create_progress_artifact, create_table_artifact, update_progress_artifact
from prefect.futures import PrefectFuture, as_completed

from openmobile_core.errors import OpenMobileError
from openmobile_core.store import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from openmobile_core.store.runs import RunRepo, shard_id

# (app, params recorded on the shard, params asked for now) → the params to run it with; raises a
# ConfigError when the stage cannot honour the change (e.g. fewer exploration sessions).
Reconcile = Callable[[str, dict[str, Any], dict[str, Any]], dict[str, Any]]


def honour_asked(app: str, recorded: dict[str, Any], asked: dict[str, Any]) -> dict[str, Any]:
    """The ``Reconcile`` of a stage that can honour any change by running the shard again."""
    return asked


def split_shard_name(name: str) -> tuple[str, str]:
    """(app, slice) of a shard's name: its app, or ``app:slice`` for one slice of an app's work
    (package names never hold a ':')."""
    app, _, slice_ = name.partition(":")
    return app, slice_


@dataclass(frozen=True, slots=True)
class ShardWork:
    app: str  # the shard's name: its app, or ``app:slice``
    shard_id: str
    params: dict[str, Any]


@dataclass(frozen=True, slots=True)
class ShardPlan:
    stage: str
    run: str
    todo: tuple[ShardWork, ...]
    skipped: tuple[str, ...]


def plan_shards(
    runs: RunRepo,
    run: str,
    stage: str,
    asked: dict[str, dict[str, Any]],
    reconcile: Reconcile,
    *,
    redo: bool = False,
) -> ShardPlan:
    """The skip-done rule, the same for every flow: a new shard runs with the params asked; an
    existing one is reconciled with what it recorded, and is skipped only when it is done and the
    reconciled params are the ones it recorded, unless ``redo`` (an explicit request to redo the
    stage's work, e.g. re-annotating every screen). Reads only: ``open_shards`` writes the plan."""
    todo: list[ShardWork] = []
    skipped: list[str] = []
    for app, params in asked.items():
        sid = shard_id(run, stage, *split_shard_name(app))
        existing = runs.shard(sid)
        if existing is None:
            todo.append(ShardWork(app, sid, dict(params)))
            continue
        merged = reconcile(app, existing.params, params)
        if existing.status == "done" and merged == existing.params and not redo:
            skipped.append(app)
        else:
            todo.append(ShardWork(app, sid, merged))
    return ShardPlan(stage, run, tuple(todo), tuple(skipped))


def open_shards(runs: RunRepo, plan: ShardPlan) -> None:
    """Create the planned shards and record the params each is about to run with."""
    for work in plan.todo:
        app, slice_ = split_shard_name(work.app)
        runs.ensure_shard(plan.run, plan.stage, app, slice_, params=work.params)
        runs.set_params(work.shard_id, work.params)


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


class ShardsFailed(OpenMobileError):
    """Some shards of a stage failed (their errors are in the store and in ``summaries``); the others
    are done. Raised at the end of a stage flow so its flow run ends Failed in Prefect, never
    Completed with failures inside; callers that go on (the pipeline, rerun) take ``summaries``."""

    transient = False

    def __init__(self, summaries: dict[str, dict[str, Any]]) -> None:
        self.summaries = summaries
        failed = [
            f"{stage} {name}: {error[:200]}"
            for stage, s in summaries.items()
            for name, error in sorted(s["failed"].items())
        ]
        super().__init__(f"{len(failed)} shard(s) failed:\n  " + "\n  ".join(failed))

    def __reduce__(self):  # Prefect may persist the exception: rebuild it from its data
        return (type(self), (self.summaries,))

    @property
    def summary(self) -> dict[str, Any]:
        """The one stage's summary (a stage flow raises with one)."""
        return next(iter(self.summaries.values()))


def finish(summary: dict[str, Any]) -> dict[str, Any]:
    """A stage flow's return: its summary, or ``ShardsFailed`` when any shard failed."""
    if summary["failed"]:
        raise ShardsFailed({str(summary["stage"]): summary})
    return summary


def summary_of(call: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """Call a stage flow and return its summary whether or not some of its shards failed."""
    try:
        return call()
    except ShardsFailed as exc:
        return exc.summary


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


def publish_table(stage: str, run: str, rows: list[dict[str, Any]], store: Store | None = None) -> None:
    """The stage's table artifact, one row per shard (``shard`` or ``app`` names it); with ``store``,
    each row also gets the shard's model calls and their cost."""
    if rows and store is not None:
        costs = LlmCallRepo(store).shard_costs(run)
        for row in rows:
            name = str(row.get("shard") or row.get("app"))
            calls, cost = costs.get(shard_id(run, stage, *split_shard_name(name)), (0, 0.0))
            row["model calls"] = calls
            row["cost"] = "unknown" if cost is None else f"{cost:.4f}"
    if rows:
        create_table_artifact(
            table=rows,
            key=artifact_key(stage, run, "apps"),
            description=f"{stage}: one row per app for run {run}",
        )
