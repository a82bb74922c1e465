"""A synthesized task's goal: validated against the app's checker vocabulary and the phone state the
task starts from (the paper's "executable" rule), or obtained from the ``goal`` role and then validated."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from functools import lru_cache
from types import ModuleType
from typing import TYPE_CHECKING, Any

from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.task_goal import TASK_GOAL, GoalInput
from openmobile_core.llm.prompts.task_synthesis import SynthesizedTask
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.tasks import Goal, GoalCheck

if TYPE_CHECKING:
    from openmobile_core.sim.phone import Phone

UNVERIFIABLE_DEVICE = "not a simulated app: no checker can read its data, rollout falls back to the judge"


def _sim() -> ModuleType:
    # Lazily, as device/pool.py does: a real-device run (verifiable=False) never imports the simulator.
    from openmobile_core.sim import checks

    return checks


@lru_cache(maxsize=32)
def initial_phone(seed: int | None) -> Phone:
    """The phone a task is synthesized against and rollout starts from (``SimDevice.reset_app``).
    Built once per seed and shared (every task of a seed validates against it): read it, never act
    on it — the checks are pure predicates over its state."""
    from openmobile_core.sim.phone import Phone  # lazily, see _sim

    return Phone(seed=0 if seed is None else seed)


def _problems(goal: Goal, app: str, phone: Phone) -> list[str]:
    """Everything that makes ``goal`` non-executable on ``phone``; empty when it is fine."""
    sim_checks = _sim()
    problems: list[str] = []
    created: set[tuple[str, tuple[Any, ...]]] = set()
    used: list[tuple[GoalCheck, str, tuple[Any, ...]]] = []
    for check in goal.checks:
        if check.app != app:
            problems.append(f"check {check.name!r} is for {check.app!r}, the task's app is {app!r}")
            continue
        spec = sim_checks.spec_of(app, check.name)
        if spec is None:
            problems.append(f"{check.name!r} is not in the vocabulary of {app}")
            continue
        arg_problems = spec.arg_problems(check.args)
        problems += [f"{check.name}: {p}" for p in arg_problems]
        if arg_problems or spec.entity is None:
            continue
        key = spec.entity_key(check.args)
        assert key is not None
        if spec.entity.must_exist:
            used.append((check, spec.entity.kind, key))
        else:
            created.add((spec.entity.kind, key))
    for check, kind, key in used:
        if (kind, key) not in created and not sim_checks.entity_exists(app, kind, key, phone):
            spec = sim_checks.spec_of(app, check.name)
            assert spec is not None and spec.entity is not None
            index = {p.name: i for i, p in enumerate(spec.params)}
            name = ", ".join(str(check.args[index[n]]) for n in spec.entity.params)
            problems.append(f"{check.name}: no {kind} {name!r} on the phone the task starts from")
    return problems


def _holds(goal: Goal, phone: Phone) -> bool:
    return all(_sim().holds(c.app, c.name, c.args, phone) for c in goal.checks)


def validate_goal(goal: Goal, *, app: str, seed: int | None, phone: Phone | None = None) -> Goal:
    """``goal`` with status ``valid`` or ``invalid`` (and the reason). An ``unverifiable`` goal without
    checks is returned as it is; ``phone`` (the untouched ``Phone(seed)``) may be passed to save
    building it."""
    if goal.status == "unverifiable" and not goal.checks and goal.answer is None:
        return goal
    if not _sim().is_simulated(app):
        return replace(goal, status="unverifiable", reason=UNVERIFIABLE_DEVICE)
    if not goal.checks and goal.answer is None:
        return replace(goal, status="invalid", reason="the goal has neither checks nor an expected answer")
    phone = phone or initial_phone(seed)
    problems = _problems(goal, app, phone)
    if problems:
        return replace(goal, status="invalid", reason="; ".join(problems))
    try:
        already = bool(goal.checks) and _holds(goal, phone)
    except (TypeError, ValueError, AttributeError, KeyError) as exc:
        return replace(goal, status="invalid", reason=f"a check failed to evaluate: {exc}")
    if already and goal.answer is None:
        return replace(
            goal, status="invalid", reason="the goal already holds on the untouched phone (trivial)"
        )
    return replace(goal, status="valid", reason="")


def vocabulary_json(app: str) -> tuple[dict[str, Any], ...]:
    return tuple(spec.to_dict() for spec in _sim().vocabulary(app))


def entities_json(app: str, phone: Phone) -> dict[str, list[list[Any]]]:
    return {kind: [list(key) for key in keys] for kind, keys in _sim().entities(app, phone).items()}


def resolve_goal(
    client: ModelClient,
    task: SynthesizedTask,
    *,
    app: str,
    app_label: str,
    seed: int | None,
    verifiable: bool,
) -> tuple[Goal, Producer | None]:
    """The task's validated goal and who proposed it: None when no call was made (a real device, or the
    offline generator's own goal, whose producer is the task's). Model errors propagate."""
    if not verifiable or not _sim().is_simulated(app):
        return Goal(status="unverifiable", reason=UNVERIFIABLE_DEVICE), None
    if task.goal is not None:
        return validate_goal(task.goal, app=app, seed=seed), None
    phone = initial_phone(seed)
    inputs = GoalInput(task.task, app, app_label, vocabulary_json(app), entities_json(app, phone))
    result = client.run_detailed(TASK_GOAL, inputs)
    proposed, producer = result.value, result.info.producer
    if proposed.unverifiable:
        return Goal(status="unverifiable", reason=proposed.reason), producer
    goal = Goal(
        checks=tuple(GoalCheck(app, c.name, _json_args(c.args)) for c in proposed.checks),
        answer=proposed.answer,
        status="invalid",
    )
    return validate_goal(goal, app=app, seed=seed, phone=phone), producer


def _json_args(args: Sequence[Any]) -> tuple[Any, ...]:
    # A model writes lists where the vocabulary says str_list; keep them as lists (JSON round trip).
    return tuple(list(a) if isinstance(a, tuple) else a for a in args)
