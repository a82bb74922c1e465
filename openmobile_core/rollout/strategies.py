"""The four rollout strategies: who of expert and learner acts at each step, and what is recorded of it.

A ``Controller`` is built fresh for every play of an episode (a replay after a device error starts
from the same state), with its randomness seeded from the task seed, strategy and round. It sees the
step's ``StepView`` plus the episode's observations and goal distances so far, and returns a
``Turn``: the acting seat and its proposal, the other seat's proposal when it was asked, the monitor
verdict that preceded the step, and whether the step is the first of an expert takeover.
"""

from __future__ import annotations

import hashlib
import random
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Protocol, TypeVar

from openmobile_core.config import RolloutConfig
from openmobile_core.errors import ConfigError, HierarchyParseError
from openmobile_core.rollout.policy import (
    Monitor,
    MonitorOutcome,
    MonitorView,
    Observation,
    Policy,
    Proposal,
    StepView,
)
from openmobile_core.store.records.rollout import Actor
from openmobile_core.ui.actions import Action
from openmobile_core.ui.hierarchy import parse_hierarchy, topmost_at

# Two taps on no element count as one target when they are this close on the 0–999 grid.
_SAME_SPOT = 20
_POINTED = ("click", "long_press", "swipe")
# Actions that end an episode: the learner may never execute them under random switching.
ENDING = ("terminate", "answer")


@dataclass(frozen=True, slots=True)
class Seats:
    """The policies and monitor a strategy plays with (None where the strategy does not need one)."""

    expert: Policy | None = None
    learner: Policy | None = None
    monitor: Monitor | None = None


@dataclass(frozen=True, slots=True)
class Turn:
    actor: Actor
    proposal: Proposal
    other: Proposal | None = None
    monitor: MonitorOutcome | None = None
    intervention: bool = False


class Controller(Protocol):
    def turn(
        self, view: StepView, observations: Sequence[Observation], distances: Sequence[int | None]
    ) -> Turn:
        """``observations``/``distances`` hold every screen so far, ``view.observation`` last."""
        ...


def strategy_rng(seed: int | None, strategy: str, round: int, task_id: str) -> random.Random:
    """The strategy's own random stream: the same for every play of the same episode."""
    digest = hashlib.sha256(f"{seed}:{strategy}:{round}:{task_id}".encode()).digest()
    return random.Random(int.from_bytes(digest[:8], "big"))


_T = TypeVar("_T")


def _need(seat: _T | None, name: str, strategy: str) -> _T:
    if seat is None:
        raise ConfigError(f"strategy {strategy} needs a {name}")
    return seat


class ExpertOnly:
    """Expert distillation: the expert acts at every step."""

    def __init__(self, expert: Policy) -> None:
        self.expert = expert

    def turn(
        self, view: StepView, observations: Sequence[Observation], distances: Sequence[int | None]
    ) -> Turn:
        return Turn("expert", self.expert.propose(view))


class LearnerOnly:
    """Self-evolution: the learner acts at every step; success is labelled afterwards (checks/judge)."""

    def __init__(self, learner: Policy) -> None:
        self.learner = learner

    def turn(
        self, view: StepView, observations: Sequence[Observation], distances: Sequence[int | None]
    ) -> Turn:
        return Turn("learner", self.learner.propose(view))


def _target(action: Action, observation: Observation) -> str | None:
    """The path of the interactable element under the action's point, None when there is none."""
    try:
        elements = parse_hierarchy(observation.hierarchy)
    except HierarchyParseError:
        return None
    x, y = action.pixel(observation.size)
    hit = topmost_at(elements, x, y)
    return hit.path if hit is not None else None


def _norm(text: str | None) -> str:
    return " ".join((text or "").casefold().split())


def disagree(a: Action, b: Action, observation: Observation) -> bool:
    """Different action type, or a different target: the element under the point for pointed actions
    (not raw coordinates: two taps on one button agree), the direction for swipes, the value for
    type/answer, the button, the terminate status."""
    if a.type != b.type:
        return True
    if a.type in _POINTED:
        ta, tb = _target(a, observation), _target(b, observation)
        if ta is None and tb is None:
            assert a.coordinate is not None and b.coordinate is not None
            far = max(abs(p - q) for p, q in zip(a.coordinate, b.coordinate, strict=True)) > _SAME_SPOT
            if far:
                return True
        elif ta != tb:
            return True
        if a.type == "swipe":
            return _direction(a) != _direction(b)
        return False
    if a.type in ("type", "answer"):
        return _norm(a.text) != _norm(b.text)
    if a.type == "system_button":
        return a.button != b.button
    if a.type == "terminate":
        return a.status != b.status
    return False


def _direction(action: Action) -> tuple[int, int]:
    assert action.coordinate is not None and action.coordinate2 is not None
    dx = action.coordinate2[0] - action.coordinate[0]
    dy = action.coordinate2[1] - action.coordinate[1]
    if abs(dx) >= abs(dy):
        return ((dx > 0) - (dx < 0), 0)
    return (0, (dy > 0) - (dy < 0))


class RandomSwitch:
    """Both propose every step; on a disagreement the learner's action is used with probability
    ``p`` — except an ending action (terminate/answer), which the learner may never execute. On an
    agreement the expert's proposal (same action) is the step's."""

    def __init__(self, expert: Policy, learner: Policy, p: float, rng: random.Random) -> None:
        self.expert, self.learner, self.p, self.rng = expert, learner, p, rng

    def turn(
        self, view: StepView, observations: Sequence[Observation], distances: Sequence[int | None]
    ) -> Turn:
        expert = self.expert.propose(view)
        learner = self.learner.propose(view)
        if not disagree(expert.action, learner.action, view.observation):
            return Turn("expert", expert, other=learner)
        # Draw on every disagreement, also the learner's ending ones, so that the stream does not
        # depend on which action the learner chose.
        use_learner = self.rng.random() < self.p
        if use_learner and learner.action.type not in ENDING:
            return Turn("learner", learner, other=expert)
        return Turn("expert", expert, other=learner)


class ErrorIntervention:
    """The paper's strategy: the learner acts; before each learner step after the first the monitor
    judges the last move; on a deviation the expert takes over with the monitor's analysis, acts
    ``min_expert_steps`` steps, then hands back; after ``max_interventions`` takeovers the expert
    keeps control."""

    def __init__(self, expert: Policy, learner: Policy, monitor: Monitor, *, min_expert_steps: int,
                 max_interventions: int) -> None:  # fmt: skip
        self.expert, self.learner, self.monitor = expert, learner, monitor
        self.min_expert_steps = min_expert_steps
        self.max_interventions = max_interventions
        self.interventions = 0
        self.expert_left = 0  # expert steps still owed by the current takeover
        self.learner_steps = 0

    @property
    def expert_keeps_control(self) -> bool:
        return 0 < self.max_interventions <= self.interventions

    def turn(
        self, view: StepView, observations: Sequence[Observation], distances: Sequence[int | None]
    ) -> Turn:
        if self.expert_left > 0 or self.expert_keeps_control:
            self.expert_left = max(self.expert_left - 1, 0)
            return Turn("expert", self.expert.propose(view))
        verdict = None
        if self.learner_steps > 0 and len(observations) >= 2:
            verdict = self.monitor.check(
                MonitorView(view.task, view.history, observations[-1], observations[-2], tuple(distances))
            )
            if verdict.record.deviated and self.interventions < self.max_interventions:
                self.interventions += 1
                self.expert_left = self.min_expert_steps - 1
                guided = replace(
                    view, guidance=verdict.record.reason, guidance_summary=verdict.record.summary
                )
                return Turn("expert", self.expert.propose(guided), monitor=verdict, intervention=True)
        self.learner_steps += 1
        return Turn("learner", self.learner.propose(view), monitor=verdict)


def make_controller(strategy: str, seats: Seats, config: RolloutConfig, rng: random.Random) -> Controller:
    if strategy == "expert":
        return ExpertOnly(_need(seats.expert, "expert", strategy))
    if strategy == "self_evolution":
        return LearnerOnly(_need(seats.learner, "learner", strategy))
    if strategy == "random_switch":
        return RandomSwitch(
            _need(seats.expert, "expert", strategy),
            _need(seats.learner, "learner", strategy),
            config.switch_probability,
            rng,
        )
    if strategy == "error_intervention":
        return ErrorIntervention(
            _need(seats.expert, "expert", strategy),
            _need(seats.learner, "learner", strategy),
            _need(seats.monitor, "monitor", strategy),
            min_expert_steps=config.min_expert_steps,
            max_interventions=config.max_interventions,
        )
    raise ConfigError(f"unknown rollout strategy {strategy!r}")


def needed_seats(strategy: str) -> tuple[str, ...]:
    """Which of expert, learner and monitor ``strategy`` plays with."""
    return {
        "expert": ("expert",),
        "self_evolution": ("learner",),
        "random_switch": ("expert", "learner"),
        "error_intervention": ("expert", "learner", "monitor"),
    }[strategy]
