"""Trajectory success judge (self-evolution keeps only judged successes) — ours, per paper §3.2."""

from __future__ import annotations

from dataclasses import dataclass

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply, history_block


@dataclass(frozen=True, slots=True)
class JudgeInput:
    """A finished trajectory: the instruction, its actions, and its last screens (oldest first, the
    final one last; images and/or the final tree)."""

    instruction: str
    history: tuple[str, ...]
    final_pngs: tuple[bytes, ...] = ()
    final_hierarchy_xml: str = ""  # read by the offline judge; not shown to a model
    answer: str | None = None  # the agent's answer for question-answering tasks
    ended_with: str = ""  # "terminate(success)", "terminate(failure)", "answer", "max_steps", …
    app_name: str = ""


@dataclass(frozen=True, slots=True)
class Judgement:
    success: bool
    reason: str


class JudgementOut(Reply):
    success: bool
    reason: str = ""


SYSTEM = """You judge whether a GUI agent completed a task on an Android phone. You see the task instruction, the full list of the agent's actions, how the episode ended, the agent's answer if the task asks a question, and the last screenshots of the episode (the final screen last).

The task succeeded only if every requirement of the instruction is met in the final state (right app, right values, saved where saving is needed) or, for a question, the answer is correct and in the requested format according to what the screens show. Claiming success is not enough: judge from the evidence. If the evidence is insufficient, judge it a failure.

Answer with one JSON object only, no markdown and no extra text:
{"success": true or false, "reason": "<the evidence for your verdict>"}"""


class SuccessJudgePrompt(
    Prompt[JudgeInput, Judgement], id="success_judge", version="2", role="judge", schema=JudgementOut
):
    def format_input(self, inputs: JudgeInput) -> list[Message]:
        text = (
            (f"App: {inputs.app_name}\n" if inputs.app_name else "")
            + f"Task instruction: {inputs.instruction}\n\n"
            + f"Actions:\n{history_block(inputs.history)}\n\n"
            + f"Episode ended with: {inputs.ended_with or 'unknown'}\n"
            + (f"Agent's answer: {inputs.answer}\n" if inputs.answer is not None else "")
        )
        if not inputs.final_pngs:
            return [system(SYSTEM), user(text + "\n(No final screenshot is available.)")]
        images = [ImagePart(png) for png in inputs.final_pngs]
        n = len(images)
        note = (
            "The image is the final screen."
            if n == 1
            else f"The {n} images are the last {n} screens of the episode in order; the last one is the final screen."
        )
        return [system(SYSTEM), user(*images, text + "\n" + note)]

    def format_output(self, parsed: JudgementOut, inputs: JudgeInput) -> Judgement:
        return Judgement(parsed.success, parsed.reason.strip())


SUCCESS_JUDGE = SuccessJudgePrompt()
