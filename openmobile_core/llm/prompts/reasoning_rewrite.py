"""The rewriter turning one step's raw response into training reasoning: thinking and a conclusion (paper §3.3).

The input carries the screenshot with a red marker already drawn at the action point (the
caller draws it: ``rollout.rewrite.mark_action``), the raw response, and — when the expert took
over at this step — the monitor's reason, so the rewritten thinking can say what it recovers from.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply, history_block
from openmobile_core.llm.structured import OutputInvalid
from openmobile_core.ui.actions import Action

# The paper asks for 100–200 words of thinking and 1–2 sentences of conclusion; replies are
# re-asked only when far outside that, so a model's slightly long answer is not paid for twice.
MIN_THINKING_WORDS = 60
MAX_THINKING_WORDS = 300
MAX_CONCLUSION_WORDS = 60


@dataclass(frozen=True, slots=True)
class RewriteInput:
    """One step: ``marked_png`` is the screen the action was taken on, with the action point marked."""

    instruction: str
    history: tuple[str, ...]  # the summaries of the previous steps, oldest first
    marked_png: bytes
    action: Action
    raw_response: str = ""  # the acting policy's reply (or its offline rendering)
    monitor_reason: str = ""  # set when an intervention happened at this step
    original_thought: str = ""


@dataclass(frozen=True, slots=True)
class RewrittenReasoning:
    thinking: str
    conclusion: str


class RewriteOut(Reply):
    thinking: str = Field(min_length=1)
    conclusion: str = Field(min_length=1)


SYSTEM = """You rewrite the reasoning of one step of a GUI agent's trajectory on an Android phone, for training a new agent. You see the task instruction, the steps taken before this one, the agent's raw response at this step, the screen on which the action was taken with the action point marked in red, and, when another agent had just deviated from the task and this step is the takeover, the monitor's description of that deviation.

Write the reasoning a careful agent would have before taking exactly this action:
- "thinking" (100 to 200 words): what on the screen matters for the task, what has been done and what remains, why this action is the right next step, and — when the monitor described a deviation — what went wrong and how this action starts to recover from it.
- "conclusion" (1 to 2 sentences): the decision, naming the action and its target.

Refer to elements by their visible text or role, not by coordinates or the red marker. Do not mention the raw response, the monitor or another agent, and do not describe any action other than the given one.

Answer with one JSON object only, no markdown and no extra text:
{"thinking": "<100-200 words>", "conclusion": "<1-2 sentences>"}"""


class ReasoningRewritePrompt(
    Prompt[RewriteInput, RewrittenReasoning],
    id="reasoning_rewrite",
    version="2",
    role="rewriter",
    schema=RewriteOut,
):
    def format_input(self, inputs: RewriteInput) -> list[Message]:
        text = (
            f"Task instruction: {inputs.instruction}\n\n"
            f"Previous steps:\n{history_block(inputs.history)}\n\n"
            f"Action taken at this step: {inputs.action.to_json()}\n"
            f"Raw response at this step:\n{inputs.raw_response.strip() or inputs.original_thought or '(none)'}\n"
        )
        if inputs.monitor_reason:
            text += f"\nThe monitor's description of the deviation this step recovers from: {inputs.monitor_reason}\n"
        text += (
            "\nThe image is the screen on which this action was taken; the red marker shows the action point."
        )
        return [system(SYSTEM), user(ImagePart(inputs.marked_png), text)]

    def format_output(self, parsed: RewriteOut, inputs: RewriteInput) -> RewrittenReasoning:
        thinking = " ".join(parsed.thinking.split())
        conclusion = " ".join(parsed.conclusion.split())
        words = len(thinking.split())
        if not MIN_THINKING_WORDS <= words <= MAX_THINKING_WORDS:
            raise OutputInvalid(f"thinking has {words} words; write 100 to 200 words")
        if len(conclusion.split()) > MAX_CONCLUSION_WORDS:
            raise OutputInvalid("conclusion is too long; write 1 to 2 sentences")
        return RewrittenReasoning(thinking, conclusion)


REASONING_REWRITE = ReasoningRewritePrompt()
