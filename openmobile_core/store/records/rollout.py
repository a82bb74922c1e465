"""The rollout stage's records: one trajectory (a task played under a strategy) and its steps.

A step is what the acting policy saw and did; a trajectory is the episode's outcome with every
success signal kept apart (the agent's claim, the goal checks, the judge) and the one the export
uses named. Actions are the validated mobile_use ``Action`` (0–999 grid) with the screen size, so the
pixel action is always recoverable with the one divisor.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.producer import Producer
from openmobile_core.ui.actions import Action

Strategy = Literal["expert", "self_evolution", "random_switch", "error_intervention"]
STRATEGIES: tuple[str, ...] = ("expert", "self_evolution", "random_switch", "error_intervention")
# Strategies where two policies share an episode; in the others one policy plays every step.
SWITCHING: frozenset[str] = frozenset({"random_switch", "error_intervention"})
Actor = Literal["expert", "learner"]
# done: the episode ran to an end (terminate, answer, step limit, a guard); failed: it could not be
# played (a permanent model or device error after the episode's attempts), with the error kept.
TrajectoryStatus = Literal["done", "failed"]
SuccessSource = Literal["checks", "judge", "claimed"]
# Why an episode ended.
EndReason = Literal[
    "terminated",  # the acting policy said terminate(success|failure)
    "answered",  # the acting policy answered (information tasks)
    "max_steps",
    "repeated_action",  # the same action rollout.repeat_limit times in a row
    "left_app_dialog",  # a crash/ANR dialog the episode could not recover from
    "policy_error",  # a reply that never validated (recorded, permanent)
    "device_error",  # the device failed on every attempt of the episode
]


@dataclass(frozen=True, slots=True)
class MonitorRecord:
    """The monitor's verdict before a learner step: did the previous action deviate, and why."""

    deviated: bool
    reason: str
    summary: str = ""  # progress so far, handed to the expert on an intervention
    producer: Producer | None = None


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One step of a trajectory. ``index`` counts from 0; ``screenshot_sha`` is the screen the
    action was chosen on (a blob); ``distance`` the ground-truth plan length to the goal on that
    screen (simulated phone only, else None)."""

    trajectory_id: str
    index: int
    actor: Actor
    action: Action
    thought: str
    summary: str  # one line naming the action, as later steps' history shows it
    screenshot_sha: str
    screen_size: tuple[int, int]
    producer: Producer
    hierarchy_sha: str | None = None  # blob with ext "xml"
    state_id: str | None = None  # the simulated phone's ground-truth screen state
    other_action: Action | None = None  # the other policy's proposal, when it was asked
    other_producer: Producer | None = None
    monitor: MonitorRecord | None = None
    intervention: bool = False  # the expert took over at this step (after a deviation)
    call_ids: tuple[str, ...] = ()
    latency_s: float = 0.0
    cost: float | None = 0.0
    distance: int | None = None
    error_recovery: bool = False
    raw_response: str = ""  # the acting policy's reply text (models) or its rendering (offline)
    rewritten_thought: str | None = None
    rewritten_conclusion: str | None = None
    rewrite_producer: Producer | None = None

    @property
    def id(self) -> str:
        return step_id(self.trajectory_id, self.index)


@dataclass(frozen=True, slots=True)
class TrajectoryRecord:
    """One episode of ``task_id`` under ``strategy`` (``round`` counts self-evolution rounds, 0
    elsewhere). ``success`` is the signal ``success_source`` names; the others stay for analysis."""

    id: str
    run_id: str
    task_id: str
    app: str
    strategy: Strategy
    round: int
    status: TrajectoryStatus
    instruction: str
    seed: int | None
    steps: int
    end_reason: EndReason
    expert_model: str
    learner_model: str | None = None
    agent_claimed_success: bool | None = None
    verified_success: bool | None = None
    judge_success: bool | None = None
    success_source: SuccessSource | None = None
    success: bool | None = None
    answer: str | None = None
    error_recoveries: int = 0
    interventions: int = 0
    expert_steps: int = 0
    learner_steps: int = 0
    cost: float | None = 0.0
    latency_s: float = 0.0
    attempts: int = 1
    error: str | None = None
    judge_producer: Producer | None = None
    final_screenshot_sha: str | None = None


def becomes_sample(strategy: str, actor: str, sample_policies: Sequence[str] = ("expert",)) -> bool:
    """Whether a step of ``actor`` becomes a training sample: in a switching strategy only the
    ``sample_policies``' steps do (the others stay in the history), in a single-policy strategy every
    step does. The one rule the rollout's rewrite and the export share."""
    return strategy not in SWITCHING or actor in sample_policies


def trajectory_id(run_id: str, task_id: str, strategy: str, round: int) -> str:
    return stable_id("traj", run_id, task_id, strategy, round)


def step_id(trajectory_id: str, index: int) -> str:
    return stable_id("step", trajectory_id, index)
