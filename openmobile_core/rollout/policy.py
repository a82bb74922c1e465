"""The seams of the rollout: what a policy and the monitor see, and what they return.

Every acting policy — a model behind the Qwen3-VL ``mobile_use`` prompt or the offline planner and
noisy learner — implements ``Policy``; every monitor implements ``Monitor``. The episode loop and the
strategies only ever talk to these, so a strategy cannot tell which backend answered (only the
``Producer`` on what they return says).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import Actor, MonitorRecord
from openmobile_core.store.records.tasks import Goal
from openmobile_core.ui.actions import Action


@dataclass(frozen=True, slots=True)
class EpisodeTask:
    """The task an episode plays: its instruction for the policies, its goal for verification (and
    for the offline planner, which plans toward the goal checks on the simulated phone)."""

    task_id: str
    app: str
    app_label: str
    instruction: str
    goal: Goal
    seed: int | None


@dataclass(frozen=True, slots=True)
class Observation:
    """One stable screen of an episode, before the step with the same ``index``."""

    index: int
    screenshot: bytes
    screenshot_sha: str
    hierarchy: str
    size: tuple[int, int]
    package: str
    state_id: str | None = None  # the simulated phone's ground truth; None on real devices


@dataclass(frozen=True, slots=True)
class StepView:
    """What the acting policy is given for one step."""

    task: EpisodeTask
    observation: Observation
    history: tuple[str, ...]  # the summaries of the steps already executed, oldest first
    previous: Observation | None = None
    # Set on an intervention: the monitor's analysis, handed to the expert taking over.
    guidance: str = ""
    guidance_summary: str = ""


@dataclass(frozen=True, slots=True)
class Proposal:
    """A policy's next action with its reasoning. ``summary`` is the one line that later steps'
    history shows; ``raw_response`` the reply text (a model's) or its rendering (offline)."""

    action: Action
    thought: str
    summary: str
    producer: Producer
    raw_response: str = ""
    call_ids: tuple[str, ...] = ()
    latency_s: float = 0.0
    cost: float | None = 0.0


class Policy(Protocol):
    """An acting policy. ``actor`` says which seat it takes (expert or learner)."""

    actor: Actor
    model: str  # the model or offline implementation name, for the trajectory row

    def propose(self, view: StepView) -> Proposal:
        """The next action; raises ``ModelOutputError`` when no reply validated (after re-asks),
        ``ModelRequestError``/``DeviceError`` as they come (``transient`` decides retries)."""
        ...


@dataclass(frozen=True, slots=True)
class MonitorView:
    """What the monitor sees before a learner step after the first: the instruction, the action
    history and the last two screens (before and after the previous action). ``distances`` are the
    ground-truth plan lengths of every observation so far (simulated phone; None elsewhere), which
    only the offline monitor reads."""

    task: EpisodeTask
    history: tuple[str, ...]
    current: Observation
    previous: Observation
    distances: tuple[int | None, ...] = ()


@dataclass(frozen=True, slots=True)
class MonitorOutcome:
    record: MonitorRecord
    call_ids: tuple[str, ...] = ()
    latency_s: float = 0.0
    cost: float | None = 0.0


class Monitor(Protocol):
    def check(self, view: MonitorView) -> MonitorOutcome: ...
