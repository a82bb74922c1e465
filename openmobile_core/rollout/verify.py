"""Verified outcomes: the goal checks on the simulated phone's final state, the judge's verdict, and
which signal a trajectory's ``success`` is. The agent's claim is kept, never trusted alone."""

from __future__ import annotations

import string
from collections.abc import Sequence
from dataclasses import dataclass

from openmobile_core.device.base import Device
from openmobile_core.device.sim import SimDevice
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.success_judge import SUCCESS_JUDGE
from openmobile_core.rollout.model_policy import judge_success
from openmobile_core.rollout.policy import EpisodeTask
from openmobile_core.sim.checks import holds
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import SuccessSource
from openmobile_core.store.records.tasks import Goal

_PUNCTUATION = str.maketrans("", "", string.punctuation)


def normalise_answer(text: str) -> str:
    """Casefold, strip punctuation, collapse whitespace: "Ava  Chen." and "ava chen" compare equal."""
    return " ".join(text.casefold().translate(_PUNCTUATION).split())


def checks_available(device: Device, goal: Goal) -> bool:
    """The goal checks can decide: a valid goal, on the simulated phone."""
    return goal.status == "valid" and isinstance(device, SimDevice) and bool(goal.checks or goal.answer)


def checks_verdict(device: Device, goal: Goal, answer: str | None) -> bool | None:
    """Every check holds on the phone's current state and, for a question, the answer matches the
    expected one (normalised); None when the checks cannot decide (see ``checks_available``)."""
    if not checks_available(device, goal):
        return None
    assert isinstance(device, SimDevice)
    phone = device.phone
    if not all(holds(c.app, c.name, c.args, phone) for c in goal.checks):
        return False
    if goal.answer is not None:
        return answer is not None and normalise_answer(answer) == normalise_answer(goal.answer)
    return True


def choose_source(configured: str, checks_decide: bool) -> SuccessSource:
    """``auto``: the checks when they can decide, else the judge. A configured ``checks`` where they
    cannot decide falls back to the judge too (the trajectory records which one was used)."""
    if configured == "claimed":
        return "claimed"
    if configured == "judge":
        return "judge"
    return "checks" if checks_decide else "judge"


@dataclass(frozen=True, slots=True)
class Verdict:
    claimed: bool
    verified: bool | None
    judged: bool
    source: SuccessSource
    success: bool
    judge_producer: Producer
    call_ids: tuple[str, ...] = ()
    cost: float | None = 0.0


def verify(
    client: ModelClient,
    device: Device,
    task: EpisodeTask,
    *,
    claimed: bool,
    answer: str | None,
    final_pngs: Sequence[bytes],
    history: Sequence[str],
    success_source: str,
    ended_with: str = "",
    final_hierarchy_xml: str = "",
    judge: bool = True,
) -> Verdict:
    """Every signal of one finished episode, read off the device's final state (call before the
    device plays anything else). ``judge=False`` (a failed episode, which a rerun plays again) asks
    no judge: a verdict on it would be paid for and thrown away; it is not judged and not a success."""
    verified = checks_verdict(device, task.goal, answer)
    if not judge:
        return Verdict(
            claimed=claimed,
            verified=verified,
            judged=False,
            source=choose_source(success_source, verified is not None),
            success=False,
            judge_producer=client.producer(SUCCESS_JUDGE),
        )
    judged, producer, call_ids, cost = judge_success(
        client,
        task,
        list(final_pngs),
        list(history),
        answer,
        ended_with=ended_with,
        final_hierarchy_xml=final_hierarchy_xml,
    )
    source = choose_source(success_source, verified is not None)
    success = {"checks": verified, "judge": judged, "claimed": claimed}[source]
    return Verdict(
        claimed=claimed,
        verified=verified,
        judged=bool(judged),
        source=source,
        success=bool(success),
        judge_producer=producer,
        call_ids=tuple(call_ids),
        cost=cost,
    )
