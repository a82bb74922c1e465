"""One app's task synthesis, end to end: candidates → generation (+ goals) → scoring → filter (what a
synthesize shard runs).

Every step is idempotent: a source done by the configured generator is not sent again, a task
scored by the configured judge is not scored again, and the filter's decision is a pure function of
the stored tasks, so a second run with the same configuration makes no model call and writes the
same rows. Failed sources (and unscored tasks) fail the shard after everything else is done; its
error is transient only when some failure was.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from openmobile_core.config import MemoryConfig, SynthesisConfig
from openmobile_core.errors import ModelError, is_transient
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.reverse_synthesis import REVERSE_SYNTHESIS
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.prompts.task_synthesis import TASK_SYNTHESIS
from openmobile_core.memory.build import ensure_app_index
from openmobile_core.memory.embed import Embedder
from openmobile_core.memory.retrieval import Retriever, load_app_memory
from openmobile_core.store.db import Store
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.memory import FunctionalityRecord
from openmobile_core.store.records.tasks import SynthesisStrategy, TaskRecord, TaskScoresRecord
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from openmobile_core.synthesis.candidates import memory_candidates, pick, reverse_candidates
from openmobile_core.synthesis.context import SourceContext, coupled_context, memory_context, reverse_context
from openmobile_core.synthesis.filter import Decision, decide, load_task_file, score_histogram, screen
from openmobile_core.synthesis.generate import GoalResolver, SourceFailure, generate_sources

STAGE = "synthesize"


@dataclass(frozen=True, slots=True)
class AppSynthesisResult:
    app: str
    strategy: str
    candidates: int  # sources the strategy could use
    sources: int  # sources picked (after the caps)
    generated_now: int  # sources sent to the generator in this attempt
    failed_sources: int
    generated: int  # tasks of the picked sources
    accepted: int
    reasons: dict[str, int] = field(default_factory=dict)  # filter reason → count (duplicates summed)
    histogram: dict[int, int] = field(default_factory=dict)  # score total → count
    examples: tuple[str, ...] = ()  # three accepted instructions, best first

    @property
    def accept_rate(self) -> float | None:
        return self.accepted / self.generated if self.generated else None

    def as_dict(self) -> dict[str, Any]:
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        out["examples"] = list(self.examples)
        out["accept_rate"] = self.accept_rate
        return out


def _by_screen(funcs: Sequence[FunctionalityRecord]) -> dict[str, list[FunctionalityRecord]]:
    out: dict[str, list[FunctionalityRecord]] = {}
    for f in funcs:
        out.setdefault(f.screen_id, []).append(f)
    return out


def synthesize_app(
    store: Store,
    client: ModelClient,
    embedder: Embedder,
    resolve_goal: GoalResolver,
    *,
    run_id: str,
    app: str,
    app_label: str,
    strategy: SynthesisStrategy,
    config: SynthesisConfig,
    memory: MemoryConfig,
    run_seed: int,
    budget: int,
    verifiable: bool,
    retry_permanent: bool = True,
) -> AppSynthesisResult:
    """One shard of the synthesize stage. ``budget`` caps the sources (per app, share of the run's);
    ``verifiable`` says whether the phone can check goals (the simulated phone) or not (real
    devices: goals are ``unverifiable``). ``retry_permanent=False`` (an automatic retry) leaves
    permanently failed sources for the next run instead of paying for them again."""
    repo, mem = TaskRepo(store), MemoryRepo(store)
    funcs = _by_screen(mem.functionalities(run_id, app))
    seed_of_screen: dict[str, int | None] = {}

    def screen_seed(screen_id: str) -> int | None:
        if screen_id not in seed_of_screen:
            screen = mem.screen(screen_id)
            seed_of_screen[screen_id] = (
                repo.observation_seed(screen.representative_observation_id) if screen else None
            )
        return seed_of_screen[screen_id]

    tasks_range = {"min_tasks": config.min_tasks_per_screen, "max_tasks": config.max_tasks_per_screen}
    if strategy == "memory":
        app_memory = load_app_memory(store, run_id, app, memory.embedding_model)
        index, _ = ensure_app_index(store, run_id, app, memory.embedding_model)
        retriever = Retriever.from_config(app_memory, memory, index)
        candidates = memory_candidates(
            [s.id for s in app_memory.screens], app_memory.neighbors, config.min_predecessors
        )
        prompt = TASK_SYNTHESIS

        def build(source_id: str) -> SourceContext:
            return memory_context(
                store,
                retriever,
                source_id,
                app=app,
                app_label=app_label,
                seed=screen_seed(source_id),
                **tasks_range,
            )
    elif strategy == "coupled":
        seeds = dict(repo.sessions(run_id, app))
        candidates = list(seeds)
        prompt = TASK_SYNTHESIS

        def build(source_id: str) -> SourceContext:
            return coupled_context(
                store, source_id, app=app, app_label=app_label, seed=seeds[source_id],
                funcs_by_screen=funcs, memory=memory, **tasks_range,
            )  # fmt: skip
    else:
        transitions = {t.id: t for t in repo.screen_transitions(run_id, app)}
        candidates = reverse_candidates(list(transitions.values()))
        seeds = dict(repo.sessions(run_id, app))
        prompt = REVERSE_SYNTHESIS

        def build(source_id: str) -> SourceContext:
            t = transitions[source_id]
            return reverse_context(
                store, t, app=app, app_label=app_label, seed=seeds.get(t.session_id), funcs_by_screen=funcs
            )

    picked = pick(candidates, budget, run_seed, app, strategy)
    producer = client.producer(prompt)
    progress = repo.sources(run_id, app, strategy)
    failed: list[SourceFailure] = []
    todo = []
    for source_id in picked:
        p = progress.get(source_id)
        if p is not None and p.status == "done" and producer.same_source(p.producer):
            continue
        if p is not None and p.status == "failed" and p.error_transient is False and not retry_permanent:
            failed.append(SourceFailure(source_id, p.error or "failed", False))  # left for the next run
            continue
        todo.append(source_id)
    generation = generate_sources(
        store, client, prompt, resolve_goal, todo, build, run_id=run_id, app=app, app_label=app_label,
        strategy=strategy, verifiable=verifiable, **tasks_range,
    )  # fmt: skip
    failed += generation.failed
    picked_set = set(picked)
    scope = [t for t in repo.tasks(run_id, app, strategy) if t.source_id in picked_set]
    score_failures = score_tasks(store, client, scope, funcs, app_label, verifiable=verifiable)
    scored = repo.tasks(run_id, app, strategy)  # once, with the scores just written
    scope = [t for t in scored if t.source_id in picked_set]
    stale = [t for t in scored if t.source_id not in picked_set]
    decisions = filter_scope(store, embedder, scope, config)
    # Tasks of sources no longer picked (a smaller budget) leave the accepted set, with a reason.
    repo.apply_filter(
        [(d.task_id, d.status, d.reason) for d in decisions] + [(t.id, "filtered", "over_cap") for t in stale]
    )
    result = _result(
        app,
        strategy,
        len(candidates),
        len(picked),
        len(todo),
        failed,
        repo.tasks(run_id, app, strategy),
        picked_set,
    )
    RunRepo(store).put_metrics(
        run_id,
        STAGE,
        app,
        {f"{strategy}.generated": result.generated, f"{strategy}.accepted": result.accepted,
         f"{strategy}.failed_sources": result.failed_sources},
    )  # fmt: skip
    if failed or score_failures:
        every = [(f.source_id, f.error, f.transient) for f in failed] + score_failures
        transient = [f for f in every if f[2]]
        first = (transient or every)[0]
        raise ModelError(
            f"{len(failed)} source(s) of {app} ({strategy}) could not be synthesized and {len(score_failures)} "
            f"task(s) not scored, {len(transient)} of them transiently (first: {first[0]}: {first[1]})",
            transient=bool(transient),
        )
    return result


def score_tasks(
    store: Store,
    client: ModelClient,
    tasks: Sequence[TaskRecord],
    funcs: dict[str, list[FunctionalityRecord]],
    app_label: str,
    *,
    verifiable: bool = True,
) -> list[tuple[str, str, bool]]:
    """Judge scores for the tasks that need them (valid or unverifiable goal, not scored by the
    configured judge); returns the failures as (task id, error, transient)."""
    judge = client.producer(TASK_SCORING)
    todo = [
        t
        for t in tasks
        if t.goal.status != "invalid" and (t.scores is None or not judge.same_source(t.scores.producer))
    ]
    inputs = [
        ScoringInput(
            app_label,
            t.instruction,
            tuple(f.description for f in funcs.get(t.source_screen_id, ()))[:30],
            # On a real device no goal is checkable and the judge is not told anything about it.
            goal_checkable=(t.goal.status == "valid" and bool(t.goal.checks or t.goal.answer))
            if verifiable
            else None,
            goal_checks=len(t.goal.checks),
        )
        for t in todo
    ]
    scored: list[tuple[str, TaskScoresRecord]] = []
    failures: list[tuple[str, str, bool]] = []
    for t, outcome in zip(todo, client.map(TASK_SCORING, inputs), strict=True):
        if outcome.error is not None:
            failures.append(
                (t.id, f"{type(outcome.error).__name__}: {outcome.error}", is_transient(outcome.error))
            )
            continue
        s = outcome.unwrap()
        assert outcome.info is not None
        scored.append(
            (
                t.id,
                TaskScoresRecord(s.complexity, s.clarity, s.reasonableness, s.reason, outcome.info.producer),
            )
        )
    TaskRepo(store).put_scores(scored)
    return failures


def filter_scope(
    store: Store, embedder: Embedder, tasks: Sequence[TaskRecord], config: SynthesisConfig
) -> list[Decision]:
    """The filter's decisions for one (run, app, strategy) scope, against the earlier runs' accepted
    tasks and the task file when configured."""
    earlier: list[TaskRecord] = []
    if tasks and config.dedup_against_runs:
        repo = TaskRepo(store)
        run_id = tasks[0].run_id
        for other in config.dedup_against_runs:
            if other != run_id:
                earlier += repo.tasks(other, tasks[0].app, status="accepted")
    pairs = [(t.id, t.instruction) for t in earlier]
    if tasks and config.dedup_against_file:
        pairs += load_task_file(config.dedup_against_file)
    # One embedding per distinct text, and none for a task steps 0–1 already decide (decide never
    # reads its row): an instruction repeated in the scope or the earlier tasks is embedded once.
    dedup = [i for i, t in enumerate(tasks) if screen(t, config) is None]
    texts = dict.fromkeys([tasks[i].instruction for i in dedup] + [text for _, text in pairs])
    row = {text: n for n, text in enumerate(texts)}
    embedded = embedder.embed(list(row)) if row else np.zeros((0, 1), dtype=np.float32)
    vectors = np.zeros((len(tasks), embedded.shape[1]), dtype=embedded.dtype)
    for i in dedup:
        vectors[i] = embedded[row[tasks[i].instruction]]
    earlier_vectors = embedded[[row[x] for _, x in pairs]] if pairs else None
    return decide(tasks, vectors, config, [i for i, _ in pairs], earlier_vectors)


def _result(
    app: str,
    strategy: str,
    candidates: int,
    sources: int,
    generated_now: int,
    failed: Sequence[SourceFailure],
    tasks: Sequence[TaskRecord],
    picked: set[str],
) -> AppSynthesisResult:
    scope = [t for t in tasks if t.source_id in picked]
    reasons: dict[str, int] = {}
    for t in scope:
        if t.status != "accepted":
            key = "duplicate" if t.reason.startswith("duplicate_of:") else (t.reason or t.status)
            reasons[key] = reasons.get(key, 0) + 1
    accepted = sorted(
        (t for t in scope if t.status == "accepted"),
        key=lambda t: (-(t.scores.total if t.scores else 0), t.id),
    )
    return AppSynthesisResult(
        app=app,
        strategy=strategy,
        candidates=candidates,
        sources=sources,
        generated_now=generated_now,
        failed_sources=len(failed),
        generated=len(scope),
        accepted=len(accepted),
        reasons=dict(sorted(reasons.items())),
        histogram=score_histogram(scope),
        examples=tuple(t.instruction for t in accepted[:3]),
    )
