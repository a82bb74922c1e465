"""One rollout shard: play a slice of an app's accepted tasks under the configured strategy and round,
verify each outcome, count error recoveries, store each trajectory atomically, then rewrite the
reasoning of the steps that become training samples.

Idempotent: a task with a done trajectory for (strategy, round) is skipped (unless ``redo``), a step
already rewritten is not rewritten again, and ids are deterministic, so a rerun after a kill writes
the same rows as an uninterrupted run. Episodes that ended on a reply that never validated (stored as
``failed`` trajectories) and sample steps whose rewrite failed fail the shard after everything else is
done, so that ``rerun --failed`` plays and rewrites just those; its error is transient only when some
failure was.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from openmobile_core.config import RolloutConfig
from openmobile_core.device.base import Device
from openmobile_core.errors import ConfigError, ModelError
from openmobile_core.llm.client import ModelClient
from openmobile_core.rollout.backends import episode_backends
from openmobile_core.rollout.episode import EpisodeOutcome, play_episode
from openmobile_core.rollout.policy import EpisodeTask
from openmobile_core.rollout.rewrite import rewrite_steps
from openmobile_core.rollout.strategies import make_controller, strategy_rng
from openmobile_core.rollout.verify import Verdict, verify
from openmobile_core.store.db import Store
from openmobile_core.store.records.rollout import StepRecord, TrajectoryRecord, becomes_sample, trajectory_id
from openmobile_core.store.records.tasks import TaskRecord
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.tasks import TaskRepo

STAGE = "rollout"


@dataclass(frozen=True, slots=True)
class RolloutShardResult:
    app: str
    strategy: str
    round: int
    played: int  # episodes played in this call
    skipped: int  # tasks with a done trajectory already
    failed: int  # played episodes recorded as failed (a policy reply that never validated)
    succeeded: int  # played episodes whose success (by the chosen source) is true
    steps: int
    error_recoveries: int
    interventions: int
    cost: float | None
    rewritten: int  # steps whose reasoning was rewritten in this call
    rewrite_failed: int = 0  # sample steps whose rewrite failed (left for a rerun)

    def as_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def episode_task(task: TaskRecord, app_label: str) -> EpisodeTask:
    return EpisodeTask(task.id, task.app, app_label, task.instruction, task.goal, task.seed)


def rollout_tasks(
    store: Store,
    client: ModelClient,
    device: Device,
    *,
    run_id: str,
    app: str,
    app_label: str,
    task_ids: Sequence[str],
    config: RolloutConfig,
    stable_timeout: float,
    shard_id: str | None = None,
    redo: bool = False,
) -> RolloutShardResult:
    client = client.bind(run_id=run_id, shard_id=shard_id)
    tasks_repo, repo = TaskRepo(store), TrajectoryRepo(store)
    strategy, round_ = config.strategy, config.round
    tasks = _load(tasks_repo, run_id, app, task_ids)
    done = set() if redo else repo.done_task_ids(run_id, strategy, round_)
    todo = [t for t in tasks if t.id not in done]
    written: list[TrajectoryRecord] = []
    for task in todo:
        written.append(
            _roll_one(store, repo, client, device, task, app_label, run_id, config, stable_timeout)
        )
    rewritten, rewrite_errors, rewrite_transient = _rewrite_samples(
        client, store, repo, run_id, [t.id for t in tasks], config
    )
    _raise_failures(app, written, rewrite_errors, rewrite_transient)
    costs = [t.cost for t in written]
    return RolloutShardResult(
        app=app,
        strategy=strategy,
        round=round_,
        played=len(written),
        skipped=len(tasks) - len(todo),
        failed=sum(t.status == "failed" for t in written),
        succeeded=sum(bool(t.success) for t in written),
        steps=sum(t.steps for t in written),
        error_recoveries=sum(t.error_recoveries for t in written),
        interventions=sum(t.interventions for t in written),
        cost=None if any(c is None for c in costs) else float(sum(c for c in costs if c is not None)),
        rewritten=rewritten,
        rewrite_failed=len(rewrite_errors),
    )


def _raise_failures(
    app: str, written: Sequence[TrajectoryRecord], rewrite_errors: Sequence[str], rewrite_transient: int
) -> None:
    """Fail the shard for its failed episodes and rewrites, or the shard would count as done and
    ``rerun --failed`` would never redo them (a failed episode is permanent: its reply never validated)."""
    episodes = [f"{t.task_id}: {t.error}" for t in written if t.status == "failed"]
    if episodes or rewrite_errors:
        first = (episodes or list(rewrite_errors))[0]
        raise ModelError(
            f"rollout of {app}: {len(episodes)} episode(s) ended on a reply that never validated and "
            f"{len(rewrite_errors)} sample step(s) could not be rewritten, {rewrite_transient} of them "
            f"transiently (first: {first[:500]})",
            transient=rewrite_transient > 0,
        )


def _load(repo: TaskRepo, run_id: str, app: str, task_ids: Sequence[str]) -> list[TaskRecord]:
    """The shard's tasks in the given order; unknown, foreign or unaccepted ids are a clear error."""
    accepted = {t.id: t for t in repo.tasks(run_id, app=app, status="accepted")}
    wanted = list(dict.fromkeys(task_ids))
    bad = [tid for tid in wanted if tid not in accepted]
    if bad:
        raise ConfigError(
            f"rollout of {app} in run {run_id}: {len(bad)} task id(s) are not accepted tasks of that app "
            f"and run: {', '.join(bad[:5])}"
        )
    return [accepted[tid] for tid in wanted]


def _roll_one(
    store: Store,
    repo: TrajectoryRepo,
    client: ModelClient,
    device: Device,
    record: TaskRecord,
    app_label: str,
    run_id: str,
    config: RolloutConfig,
    stable_timeout: float,
) -> TrajectoryRecord:
    task = episode_task(record, app_label)
    tid = trajectory_id(run_id, task.task_id, config.strategy, config.round)
    backends = episode_backends(client, device, task, config)
    models: dict[str, str | None] = {}

    def controller():
        seats = backends.seats()
        models["expert"] = seats.expert.model if seats.expert else None
        models["learner"] = seats.learner.model if seats.learner else None
        rng = strategy_rng(task.seed, config.strategy, config.round, task.task_id)
        return make_controller(config.strategy, seats, config, rng)

    outcome = play_episode(
        device,
        store.blobs,
        task,
        controller,
        trajectory_id=tid,
        config=config,
        stable_timeout=stable_timeout,
        distance=backends.distance if backends.oracle is not None else None,
    )
    # Verify on the final state before the device plays anything else.
    verdict = verify(
        client,
        device,
        task,
        claimed=outcome.claimed_success,
        answer=outcome.answer,
        final_pngs=_final_pngs(outcome),
        history=outcome.history,
        success_source=config.success_source,
        ended_with=outcome.ended_with,
        final_hierarchy_xml=outcome.final.hierarchy,
        judge=outcome.status != "failed",
    )
    trajectory = _trajectory(tid, run_id, task, config, outcome, verdict, models)
    repo.replace(trajectory, outcome.steps)
    return trajectory


def _final_pngs(outcome: EpisodeOutcome) -> list[bytes]:
    """The last two screens, oldest first (one when the episode ended on its first screen)."""
    screens = [outcome.before_final, outcome.final]
    return [o.screenshot for o in screens if o is not None]


def _trajectory(
    tid: str,
    run_id: str,
    task: EpisodeTask,
    config: RolloutConfig,
    outcome: EpisodeOutcome,
    verdict: Verdict,
    models: dict[str, str | None],
) -> TrajectoryRecord:
    steps = outcome.steps
    cost = None if outcome.cost is None or verdict.cost is None else outcome.cost + verdict.cost
    return TrajectoryRecord(
        id=tid,
        run_id=run_id,
        task_id=task.task_id,
        app=task.app,
        strategy=config.strategy,
        round=config.round,
        status=outcome.status,
        instruction=task.instruction,
        seed=task.seed,
        steps=len(steps),
        end_reason=outcome.end_reason,
        expert_model=models.get("expert") or "",
        learner_model=models.get("learner"),
        agent_claimed_success=verdict.claimed,
        verified_success=verdict.verified,
        judge_success=verdict.judged,
        success_source=verdict.source,
        success=verdict.success,
        answer=outcome.answer,
        error_recoveries=sum(s.error_recovery for s in steps),
        interventions=sum(s.intervention for s in steps),
        expert_steps=sum(s.actor == "expert" for s in steps),
        learner_steps=sum(s.actor == "learner" for s in steps),
        cost=cost,
        latency_s=outcome.latency_s,
        attempts=outcome.attempts,
        error=outcome.error,
        judge_producer=verdict.judge_producer,
        final_screenshot_sha=outcome.final.screenshot_sha,
    )


def sample_steps(trajectory: TrajectoryRecord, steps: Sequence[StepRecord]) -> list[StepRecord]:
    """The steps that become training samples (the rule the export applies, with its default
    ``sample_policies``): in done successful trajectories, the expert's steps of a switching strategy,
    every step of a single-policy one (a self-evolution learner's too)."""
    if trajectory.status != "done" or not trajectory.success:
        return []
    return [s for s in steps if becomes_sample(trajectory.strategy, s.actor)]


def _rewrite_samples(
    client: ModelClient,
    store: Store,
    repo: TrajectoryRepo,
    run_id: str,
    task_ids: Sequence[str],
    config: RolloutConfig,
) -> tuple[int, list[str], int]:
    """Rewrite the reasoning of sample steps not rewritten yet (a rerun rewrites nothing twice):
    (rewritten, the failures' errors, how many of them were transient)."""
    if not config.rewrite_reasoning:
        return 0, [], 0
    wanted = set(task_ids)
    total = transient = 0
    errors: list[str] = []
    for trajectory in repo.trajectories(run_id, strategy=config.strategy, round=config.round):
        if trajectory.task_id not in wanted:
            continue
        steps = repo.steps(trajectory.id)
        samples = sample_steps(trajectory, steps)
        if not samples:
            continue
        # rewrite_steps skips the steps already rewritten by the configured rewriter.
        rewrites = rewrite_steps(client, trajectory.instruction, samples, _screenshot(store), context=steps)
        repo.set_rewrites(rewrites)
        total += len(rewrites)
        errors += rewrites.errors
        transient += rewrites.transient
    return total, errors, transient


def _screenshot(store: Store):
    return lambda sha: store.blobs.get(sha, "png")
