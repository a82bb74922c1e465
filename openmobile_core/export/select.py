"""Which trajectories of a run are exported and which of their steps become training samples.

A trajectory is kept when it finished (``done``), passes the strategy/app filters and is successful
at the asked level; in a switching strategy it must hold an expert step (as the paper drops
trajectories the learner played alone). Every step of a kept trajectory stays in the history; the
steps whose actor is in ``sample_policies`` (every step in a single-policy strategy) become samples,
unless their thought is empty. Each left-out trajectory or step is counted under its reason.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from openmobile_core.export.options import ExportOptions
from openmobile_core.store.records.rollout import SWITCHING, StepRecord, TrajectoryRecord, becomes_sample
from openmobile_core.store.rollout import TrajectoryRepo


@dataclass(frozen=True, slots=True)
class Selected:
    """A kept trajectory, all its steps, and the indices of the steps that become samples."""

    trajectory: TrajectoryRecord
    steps: tuple[StepRecord, ...]
    samples: tuple[int, ...]


def successful(t: TrajectoryRecord, level: str) -> bool:
    """Whether ``t`` counts as a success at ``level``. A stronger signal that says no vetoes a weaker
    one: a trajectory the goal checks failed is not kept because the agent claimed success."""
    if level == "any":
        return True
    if level == "configured":
        return t.success is True
    ladder = {
        "verified": (t.verified_success,),
        "judge": (t.verified_success, t.judge_success),
        "claimed": (t.verified_success, t.judge_success, t.agent_claimed_success),
    }[level]
    for signal in ladder:
        if signal is not None:
            return signal
    return False


def reasoning(step: StepRecord, use_rewritten: bool) -> tuple[str, str]:
    """(thought, conclusion) a sample shows: the rewritten ones when asked and present."""
    if use_rewritten and step.rewritten_thought is not None:
        return step.rewritten_thought.strip(), (step.rewritten_conclusion or step.summary).strip()
    return step.thought.strip(), step.summary.strip()


def history_line(step: StepRecord, use_rewritten: bool) -> str:
    """How ``step`` appears in later steps' task progress."""
    return reasoning(step, use_rewritten)[1] or step.action.type


def _sample_indices(
    t: TrajectoryRecord, steps: list[StepRecord], options: ExportOptions, dropped: Counter[str]
) -> tuple[int, ...]:
    out = []
    for s in steps:
        if not becomes_sample(t.strategy, s.actor, options.sample_policies):
            dropped[f"step:{s.actor}_history_only"] += 1
            continue
        if options.rewrite_reasoning and s.rewritten_thought is not None and not s.rewritten_thought.strip():
            dropped["step:empty_rewritten_thought"] += 1
            continue
        if not reasoning(s, options.rewrite_reasoning)[0]:
            dropped["step:empty_thought"] += 1
            continue
        out.append(s.index)
    return tuple(out)


def _keep_reason(t: TrajectoryRecord, steps: list[StepRecord], options: ExportOptions) -> str | None:
    """Why ``t`` is left out, or None to keep it."""
    if t.status != "done":
        return "trajectory:failed"
    if not steps:
        return "trajectory:no_steps"
    if not successful(t, options.min_success):
        return f"trajectory:not_successful_{options.min_success}"
    if t.strategy in SWITCHING and not any(s.actor == "expert" for s in steps):
        return "trajectory:no_expert_step"
    return None


def select(
    repo: TrajectoryRepo,
    run_id: str,
    options: ExportOptions,
    dropped: Counter[str],
    progress: Callable[[int, int], None] | None = None,
) -> Iterator[Selected]:
    """The kept trajectories of ``run_id`` in the repo's stable order (strategy, round, app, task);
    left-out ones are counted into ``dropped``. ``progress(done, total)`` after each trajectory."""
    candidates = [
        t
        for t in repo.trajectories(run_id)
        if (not options.strategies or t.strategy in options.strategies)
        and (not options.apps or t.app in options.apps)
    ]
    for n, t in enumerate(candidates, 1):
        steps = repo.steps(t.id)
        reason = _keep_reason(t, steps, options)
        if reason is not None:
            dropped[reason] += 1
        else:
            yield Selected(t, tuple(steps), _sample_indices(t, steps, options, dropped))
        if progress is not None:
            progress(n, len(candidates))
