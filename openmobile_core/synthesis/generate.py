"""Generation: send each source's context to the ``generator`` role, give every task a goal, and
write the source's tasks and its ``done`` mark together — or record the source as failed.

Failures are data (as in annotation): a reply that never validated after the client's re-asks, a
rejected request or one that failed through every retry marks the source ``failed`` with the error
and whether it is transient; the other sources go on. A source done by the configured generator
(same backend, model, prompt and version) is never sent to a model again.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

from openmobile_core.errors import ModelOutputError, OpenMobileError, is_transient
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.base import Prompt
from openmobile_core.llm.prompts.task_synthesis import SynthesizedTask
from openmobile_core.store.db import Store
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.tasks import Goal, SynthesisStrategy, TaskRecord
from openmobile_core.store.tasks import TaskRepo, task_id
from openmobile_core.synthesis.context import SourceContext

BATCH = 16  # sources whose screenshots are in memory at once


# ``openmobile_core.synthesis.goals.resolve_goal`` (or a test double with its signature): a task's
# goal and who produced it. Injected so the stage runs without the simulator's goal vocabulary.
GoalResolver = Callable[..., tuple[Goal, Producer | None]]


@dataclass(frozen=True, slots=True)
class SourceFailure:
    source_id: str
    error: str
    transient: bool


@dataclass(frozen=True, slots=True)
class GenerationOutcome:
    generated_sources: int
    tasks: int
    failed: tuple[SourceFailure, ...]


def _batches(items: Sequence[str], size: int) -> Iterator[Sequence[str]]:
    for start in range(0, len(items), size):
        yield items[start : start + size]


def _failure(source_id: str, exc: BaseException) -> SourceFailure:
    return SourceFailure(source_id, f"{type(exc).__name__}: {exc}", is_transient(exc))


def generate_sources(
    store: Store,
    client: ModelClient,
    prompt: Prompt[Any, list[SynthesizedTask]],
    resolve_goal: GoalResolver,
    todo: Sequence[str],
    build: Callable[[str], SourceContext],
    *,
    run_id: str,
    app: str,
    app_label: str,
    strategy: SynthesisStrategy,
    min_tasks: int,
    max_tasks: int,
    verifiable: bool,
) -> GenerationOutcome:
    repo = TaskRepo(store)
    failed: list[SourceFailure] = []
    written = n_tasks = 0

    def fail(source_id: str, exc: BaseException) -> None:
        failure = _failure(source_id, exc)
        repo.mark_source_failed(run_id, app, strategy, source_id, failure.error, transient=failure.transient)
        failed.append(failure)

    def goals_for(ctx: SourceContext, tasks: list[SynthesizedTask]) -> list[tuple[Goal, Producer | None]]:
        return [
            resolve_goal(client, t, app=app, app_label=app_label, seed=ctx.seed, verifiable=verifiable)
            for t in tasks
        ]

    for batch in _batches(list(todo), BATCH):
        ready: list[SourceContext] = []
        for source_id in batch:
            try:
                ready.append(build(source_id))
            except (OpenMobileError, ValueError, KeyError) as exc:  # a missing blob or screen: record it
                fail(source_id, exc)
        outcomes = client.map(prompt, [c.inputs for c in ready])
        made: list[tuple[SourceContext, list[SynthesizedTask], Producer]] = []
        for ctx, outcome in zip(ready, outcomes, strict=True):
            if outcome.error is not None:
                fail(ctx.source_id, outcome.error)
                continue
            assert outcome.info is not None
            tasks = list(outcome.unwrap())[:max_tasks]
            if len(tasks) < min_tasks:
                fail(
                    ctx.source_id,
                    ModelOutputError(f"{len(tasks)} task(s) in the reply, at least {min_tasks} wanted"),
                )
                continue
            made.append((ctx, tasks, outcome.info.producer))
        with ThreadPoolExecutor(max_workers=max(1, min(8, len(made))), thread_name_prefix="goals") as pool:
            futures = [pool.submit(goals_for, ctx, tasks) for ctx, tasks, _ in made]
        for (ctx, tasks, producer), future in zip(made, futures, strict=True):
            try:
                goals = future.result()
            except OpenMobileError as exc:  # the goal role's call failed: the source is redone
                fail(ctx.source_id, exc)
                continue
            records = [
                TaskRecord(
                    id=task_id(run_id, strategy, ctx.source_id, i),
                    run_id=run_id,
                    app=app,
                    strategy=strategy,
                    source_screen_id=ctx.source_screen_id,
                    index=i,
                    instruction=t.task,
                    reasoning=t.reasoning,
                    goal=goal,
                    seed=ctx.seed,
                    producer=producer,
                    goal_producer=goal_producer,
                    status="pending",
                    provenance={
                        **ctx.provenance,
                        "strategy": strategy,
                        "prompt": {"id": producer.prompt_id, "version": producer.prompt_version},
                        "model": producer.model,
                        "backend": producer.backend,
                        "llm_call_id": producer.call_id,
                    },
                    source_id=ctx.source_id,
                )
                for i, (t, (goal, goal_producer)) in enumerate(zip(tasks, goals, strict=True))
            ]
            repo.write_source(run_id, app, strategy, ctx.source_id, records, producer)
            written += 1
            n_tasks += len(records)
    return GenerationOutcome(written, n_tasks, tuple(failed))
