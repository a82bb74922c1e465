"""The episode loop: reset the phone, go home, then observe → the strategy's turn → act → record.

An episode is played whole or not at all: a transient device error replays it from its start (a fresh
controller, the same seeds), up to ``rollout.episode_attempts`` plays, and the last one's error is
raised (the shard fails and is rerun). A policy reply that never validated ends the episode as a
recorded failure (``policy_error``); transient model errors propagate for the task's retry.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, replace

from openmobile_core.config import RolloutConfig
from openmobile_core.device.base import Device
from openmobile_core.errors import DeviceError, ModelOutputError
from openmobile_core.rollout.policy import EpisodeTask, Observation, StepView
from openmobile_core.rollout.recovery import error_recovery_flags
from openmobile_core.rollout.strategies import Controller, Turn
from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.records.rollout import EndReason, StepRecord, TrajectoryStatus
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform
from openmobile_core.ui.png import check_png

# Crash/ANR dialogs are drawn by Android's system UI (package "android") over the app or the
# launcher, so the foreground app does not tell; their nodes in the hierarchy do (the sim's too).
_SYSTEM_NODE = 'package="android"'
# Consecutive screens on a system dialog the policy may spend getting back into the app.
DIALOG_LIMIT = 3

Distance = Callable[[Device], int | None]


@dataclass(frozen=True, slots=True)
class EpisodeOutcome:
    """One played episode: its steps (error-recovery flags set), how it ended, its last screen."""

    steps: tuple[StepRecord, ...]
    status: TrajectoryStatus
    end_reason: EndReason
    final: Observation
    before_final: Observation | None  # the screen before the final one, for the judge's last two
    distances: tuple[int | None, ...]  # every observation's, the final one last
    history: tuple[str, ...]
    ended_with: str = ""  # terminate(success), terminate(failure), answer, or the end reason
    answer: str | None = None
    claimed_success: bool = False
    attempts: int = 1
    error: str | None = None
    cost: float | None = 0.0
    latency_s: float = 0.0


def observe(device: Device, blobs: BlobStore, index: int, stable_timeout: float) -> Observation:
    """A stable screen: the stable hierarchy dump, then the screenshot, foreground and ground truth."""
    xml = device.wait_until_stable(stable_timeout)
    png = device.screenshot()
    check_png(png, f"{device.serial}: screenshot")  # a cut-off PNG is refused before it is stored
    package = device.foreground().package
    truth = device.ground_truth()
    sha = blobs.put(png, "png")
    blobs.put(xml.encode(), "xml")
    return Observation(
        index=index,
        screenshot=png,
        screenshot_sha=sha,
        hierarchy=xml,
        size=device.screen_size(),
        package=package,
        state_id=truth.state_id if truth is not None else None,
    )


def on_system_dialog(obs: Observation) -> bool:
    return _SYSTEM_NODE in obs.hierarchy


def _sum_cost(*costs: float | None) -> float | None:
    """Unknown (None) if any part is unknown: an under-reported total would look like a real one."""
    if any(c is None for c in costs):
        return None
    return float(sum(c for c in costs if c is not None))


def _step(trajectory_id: str, obs: Observation, turn: Turn, distance: int | None) -> StepRecord:
    p, other, mon = turn.proposal, turn.other, turn.monitor
    call_ids = p.call_ids + (other.call_ids if other else ()) + (mon.call_ids if mon else ())
    return StepRecord(
        trajectory_id=trajectory_id,
        index=obs.index,
        actor=turn.actor,
        action=p.action,
        thought=p.thought,
        summary=p.summary,
        screenshot_sha=obs.screenshot_sha,
        screen_size=obs.size,
        producer=p.producer,
        hierarchy_sha=_xml_sha(obs),
        state_id=obs.state_id,
        other_action=other.action if other else None,
        other_producer=other.producer if other else None,
        monitor=mon.record if mon else None,
        intervention=turn.intervention,
        call_ids=call_ids,
        latency_s=p.latency_s + (other.latency_s if other else 0.0) + (mon.latency_s if mon else 0.0),
        cost=_sum_cost(p.cost, other.cost if other else 0.0, mon.cost if mon else 0.0),
        distance=distance,
        raw_response=p.raw_response,
    )


def _xml_sha(obs: Observation) -> str:
    # The hierarchy blob's name (observe stored it under its content hash).
    return hashlib.sha256(obs.hierarchy.encode()).hexdigest()


@dataclass
class _Play:
    """The mutable state of one play of an episode."""

    steps: list[StepRecord]
    observations: list[Observation]
    distances: list[int | None]
    history: list[str]


def play_episode(
    device: Device,
    blobs: BlobStore,
    task: EpisodeTask,
    make_controller: Callable[[], Controller],
    *,
    trajectory_id: str,
    config: RolloutConfig,
    stable_timeout: float,
    distance: Distance | None = None,
) -> EpisodeOutcome:
    """Play ``task`` to its end; ``make_controller`` is called once per play, after the reset, so a
    replay starts with fresh policies (the offline ones hold the device and seeded randomness)."""
    for attempt in range(1, config.episode_attempts + 1):
        try:
            outcome = _play_once(
                device, blobs, task, make_controller, trajectory_id, config, stable_timeout, distance
            )
        except DeviceError as exc:
            if not exc.transient or attempt == config.episode_attempts:
                raise
            continue
        return replace(outcome, attempts=attempt)
    raise AssertionError("unreachable: the last attempt returns or raises")  # pragma: no cover


def _play_once(
    device: Device,
    blobs: BlobStore,
    task: EpisodeTask,
    make_controller: Callable[[], Controller],
    trajectory_id: str,
    config: RolloutConfig,
    stable_timeout: float,
    distance: Distance | None,
) -> EpisodeOutcome:
    device.reset_app(task.app, seed=task.seed)
    device.press_key("home")
    controller = make_controller()
    play = _Play([], [], [], [])

    def look(index: int) -> Observation:
        obs = observe(device, blobs, index, stable_timeout)
        play.observations.append(obs)
        play.distances.append(distance(device) if distance is not None else None)
        return obs

    end: EndReason = "max_steps"
    answer: str | None = None
    claimed = False
    error: str | None = None
    ended_with = ""
    repeats = 0
    last_action: Action | None = None
    on_dialog = 0
    obs = look(0)
    for index in range(config.max_steps):
        on_dialog = on_dialog + 1 if on_system_dialog(obs) else 0
        if on_dialog > DIALOG_LIMIT:
            end = "left_app_dialog"
            break
        view = StepView(
            task=task,
            observation=obs,
            history=tuple(play.history),
            previous=play.observations[-2] if len(play.observations) > 1 else None,
        )
        try:
            turn = controller.turn(view, play.observations, play.distances)
        except ModelOutputError as exc:
            if exc.transient:
                raise
            end, error = "policy_error", f"{type(exc).__name__}: {exc}"
            break
        action = turn.proposal.action
        play.steps.append(_step(trajectory_id, obs, turn, play.distances[-1]))
        play.history.append(turn.proposal.summary)
        if action.type == "terminate":
            end, claimed = "terminated", action.status == "success"
            ended_with = f"terminate({action.status})"
            break
        if action.type == "answer":
            end, answer, claimed = "answered", action.text or "", True
            ended_with = "answer"
            break
        perform(device, action)
        repeats = repeats + 1 if action == last_action else 1
        last_action = action
        obs = look(index + 1)
        if repeats >= config.repeat_limit:
            end = "repeated_action"
            break
    return _outcome(play, end, ended_with or end, answer, claimed, error)


def _outcome(
    play: _Play, end: EndReason, ended_with: str, answer: str | None, claimed: bool, error: str | None
) -> EpisodeOutcome:
    # The final screen: the one after the last action (terminate/answer leave the phone as it was).
    distances = list(play.distances)
    final = play.observations[-1]
    before_final = play.observations[-2] if len(play.observations) > 1 else None
    if len(distances) == len(play.steps):  # ended without acting on the last screen seen
        distances.append(distances[-1])
    flags = error_recovery_flags(distances[: len(play.steps) + 1])
    steps = tuple(replace(s, error_recovery=f) for s, f in zip(play.steps, flags, strict=True))
    return EpisodeOutcome(
        steps=steps,
        status="failed" if end == "policy_error" else "done",
        end_reason=end,
        final=final,
        before_final=before_final,
        distances=tuple(distances),
        history=tuple(play.history),
        ended_with=ended_with,
        answer=answer,
        claimed_success=claimed,
        error=error,
        cost=_sum_cost(*(s.cost for s in steps)),
        latency_s=sum(s.latency_s for s in steps),
    )
