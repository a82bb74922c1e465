"""The model-backed side of the rollout: a policy over ``mobile_use_step``, the monitor, the success judge.

Each wraps one prompt behind the rollout's seams (``Policy``, ``Monitor``), so a strategy cannot
tell a model from the offline planner; the ``Producer`` on what they return says which answered.
"""

from __future__ import annotations

from collections.abc import Sequence

from openmobile_core.llm.caller import CallInfo
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.mobile_use_step import MOBILE_USE_STEP, StepInput
from openmobile_core.llm.prompts.monitor import MONITOR, MonitorInput
from openmobile_core.llm.prompts.success_judge import SUCCESS_JUDGE, JudgeInput
from openmobile_core.rollout.policy import (
    EpisodeTask,
    MonitorOutcome,
    MonitorView,
    Proposal,
    StepView,
)
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import Actor, MonitorRecord


def _call_ids(info: CallInfo) -> tuple[str, ...]:
    return (info.call_id,) if info.call_id else ()


class ModelPolicy:
    """An acting policy answered by ``role``'s model through the Qwen3-VL ``mobile_use`` prompt.

    On an intervention (``view.guidance`` set) the monitor's analysis is appended to the user turn,
    so the expert taking over knows what went wrong. A reply that never validates raises
    ``ModelOutputError`` (after the role's re-asks); the episode records it as a failure.
    """

    def __init__(self, client: ModelClient, role: str, actor: Actor) -> None:
        self.client = client
        self.role = role
        self.actor: Actor = actor
        self.model = client.describe(role)

    def propose(self, view: StepView) -> Proposal:
        obs = view.observation
        inputs = StepInput(
            instruction=view.task.instruction,
            history=tuple(view.history),
            screenshot_png=obs.screenshot,
            size=obs.size,
            guidance=view.guidance,
            guidance_summary=view.guidance_summary,
        )
        result = self.client.run_detailed(MOBILE_USE_STEP, inputs, role=self.role)
        out, info = result.value, result.info
        return Proposal(
            action=out.action,
            thought=out.thought,
            summary=out.summary,
            producer=info.producer,
            raw_response=out.raw,
            call_ids=_call_ids(info),
            latency_s=info.latency_s,
            cost=info.output_cost,
        )


class ModelMonitor:
    """The ``monitor`` role: did the learner's last action deviate? It sees exactly the instruction,
    the action history and the last two screens (before and after that action)."""

    def __init__(self, client: ModelClient) -> None:
        self.client = client
        self.model = client.describe(MONITOR.role)

    def check(self, view: MonitorView) -> MonitorOutcome:
        inputs = MonitorInput(
            instruction=view.task.instruction,
            history=tuple(view.history),
            current_png=view.current.screenshot,
            previous_png=view.previous.screenshot,
            app_name=view.task.app_label,
        )
        result = self.client.run_detailed(MONITOR, inputs)
        verdict, info = result.value, result.info
        record = MonitorRecord(verdict.deviated, verdict.reason, verdict.summary, info.producer)
        return MonitorOutcome(
            record, call_ids=_call_ids(info), latency_s=info.latency_s, cost=info.output_cost
        )


def judge_success(
    client: ModelClient,
    task: EpisodeTask,
    final_pngs: Sequence[bytes],
    history: Sequence[str],
    answer: str | None,
    *,
    ended_with: str = "",
    final_hierarchy_xml: str = "",
) -> tuple[bool, Producer, tuple[str, ...], float | None]:
    """The ``judge`` role's verdict on a finished episode: (success, producer, call ids, cost).

    ``final_pngs`` are the last screens, oldest first (the final one last). ``ended_with`` (e.g.
    ``terminate(success)``, ``answer``, ``max_steps``) and the final tree are what the offline
    heuristic judge (``offline:heuristic-judge``) reads; a model sees the screenshots instead.
    """
    if not ended_with and answer is not None:
        ended_with = "answer"
    inputs = JudgeInput(
        instruction=task.instruction,
        history=tuple(history),
        final_pngs=tuple(final_pngs),
        final_hierarchy_xml=final_hierarchy_xml,
        answer=answer,
        ended_with=ended_with,
        app_name=task.app_label,
    )
    result = client.run_detailed(SUCCESS_JUDGE, inputs)
    info = result.info
    return result.value.success, info.producer, _call_ids(info), info.output_cost
