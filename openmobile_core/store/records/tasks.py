"""The synthesis stage's records: a task's machine-checkable goal and the task row as the store keeps it.

A goal is plain data (app, checker name, JSON arguments) so that it can be stored, exported and read
on a machine without the simulator; evaluating it on a simulated phone is the simulator's job
(``sim/checks.py``), validating it the synthesis stage's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Literal

from openmobile_core.store.records.producer import Producer

# valid: every check names a checker of the app's vocabulary with well-typed arguments, and the
# entities it operates on exist in the task's initial state; unverifiable: no checks can be given
# (a real device, or the goal role said so) and rollout falls back to the judge; invalid: checks
# were given but failed validation (kept, marked, never accepted).
GoalStatus = Literal["valid", "unverifiable", "invalid"]
# pending: generated, not yet through the quality filter (only between a shard's steps, or after a
# shard that failed before filtering).
TaskStatus = Literal["accepted", "filtered", "pending"]
SynthesisStrategy = Literal["memory", "coupled", "reverse"]


@dataclass(frozen=True, slots=True)
class GoalCheck:
    """One predicate of the app's checker vocabulary: ``GoalCheck("com.android.settings", "wifi_is",
    (False,))`` holds when Wi-Fi is off."""

    app: str
    name: str
    args: tuple[Any, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"app": self.app, "name": self.name, "args": list(self.args)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GoalCheck:
        return cls(str(data["app"]), str(data["name"]), tuple(data.get("args", ())))


@dataclass(frozen=True, slots=True)
class Goal:
    """What must hold at the end of an episode: every check, and for an information-seeking task the
    expected ``answer`` (compared by the rollout stage, normalised)."""

    checks: tuple[GoalCheck, ...] = ()
    answer: str | None = None
    status: GoalStatus = "unverifiable"
    reason: str = ""  # why it is unverifiable or invalid

    def to_dict(self) -> dict[str, Any]:
        return {
            "checks": [c.to_dict() for c in self.checks],
            "answer": self.answer,
            "status": self.status,
            "reason": self.reason,
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Goal:
        return cls(
            tuple(GoalCheck.from_dict(c) for c in data.get("checks", ())),
            data.get("answer"),
            data.get("status", "unverifiable"),
            data.get("reason", ""),
        )

    @classmethod
    def from_json(cls, text: str) -> Goal:
        return cls.from_dict(json.loads(text))


@dataclass(frozen=True, slots=True)
class TaskScoresRecord:
    """The quality filter's judge scores (1–5 each) and who gave them."""

    complexity: int
    clarity: int
    reasonableness: int
    reason: str = ""
    producer: Producer | None = None

    @property
    def total(self) -> int:
        return self.complexity + self.clarity + self.reasonableness


@dataclass(frozen=True, slots=True)
class TaskRecord:
    """One synthesized task. ``id`` is deterministic from run, strategy, source and index; ``seed`` is
    the episode seed that recreates the phone state the task was synthesized against (the exploration
    session's seed of its source screen), so rollout starts from the data the task names."""

    id: str
    run_id: str
    app: str
    strategy: SynthesisStrategy
    source_screen_id: str
    index: int
    instruction: str
    reasoning: str
    goal: Goal
    seed: int | None
    producer: Producer
    goal_producer: Producer | None = None
    scores: TaskScoresRecord | None = None
    status: TaskStatus = "filtered"
    reason: str = ""  # low_clarity, low_reasonableness, duplicate_of:<id>, over_cap, invalid_goal
    provenance: dict[str, Any] = field(default_factory=dict)  # context screen and functionality ids
    # What the generator was given: a screen (memory), a session (coupled), a transition (reverse).
    source_id: str = ""


SourceStatus = Literal["done", "failed"]


@dataclass(frozen=True, slots=True)
class SynthesisSourceRecord:
    """Progress of one generation source (a screen, a session or a transition) of a strategy: once
    ``done`` by the configured generator it is never sent to a model again."""

    run_id: str
    app: str
    strategy: SynthesisStrategy
    source_id: str
    status: SourceStatus
    error: str | None = None
    error_transient: bool | None = None
    tasks: int = 0
    producer: Producer | None = None
