"""The expert rewriting one step's chain-of-thought for the exported sample (ours, per paper §3.3)."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply, history_block
from openmobile_core.ui.actions import Action


@dataclass(frozen=True, slots=True)
class RewriteInput:
    instruction: str
    history: tuple[str, ...]
    screenshot_png: bytes
    action: Action
    original_thought: str = ""


@dataclass(frozen=True, slots=True)
class RewrittenThought:
    thought: str


class ThoughtOut(Reply):
    thought: str = Field(min_length=1)


SYSTEM = """You write the reasoning of one step of a GUI agent's trajectory on an Android phone, for training a new agent. You see the task instruction, the actions taken so far, the current screen, the action that was taken at this step, and the original reasoning (which may be missing, terse or wrong).

Write the reasoning that a careful agent would have before taking exactly this action: what the screen shows that matters for the task, what has been done and what remains, why this action is the right next step, and — if earlier steps went wrong — how this action recovers. Refer to elements by their visible text or role, not by coordinates. Do not mention the original reasoning, and do not describe any action other than the given one. Keep it to two to five sentences.

Answer with one JSON object only, no markdown and no extra text:
{"thought": "<the reasoning>"}"""


class ReasoningRewritePrompt(
    Prompt[RewriteInput, RewrittenThought],
    id="reasoning_rewrite",
    version="1",
    role="rewriter",
    schema=ThoughtOut,
):
    def format_input(self, inputs: RewriteInput) -> list[Message]:
        text = (
            f"Task instruction: {inputs.instruction}\n\n"
            f"Actions so far:\n{history_block(inputs.history)}\n\n"
            f"Action taken at this step: {inputs.action.to_json()}\n"
            f"Original reasoning: {inputs.original_thought or '(none)'}\n\n"
            "The image is the screen on which this action was taken."
        )
        return [system(SYSTEM), user(ImagePart(inputs.screenshot_png), text)]

    def format_output(self, parsed: ThoughtOut, inputs: RewriteInput) -> RewrittenThought:
        return RewrittenThought(" ".join(parsed.thought.split()))


REASONING_REWRITE = ReasoningRewritePrompt()
