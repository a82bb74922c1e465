"""Reverse task synthesis (the OS-Genesis-style baseline, ours): one recorded transition → a low-level
instruction → a high-level task. Used by ``synthesis.strategy: reverse`` for the paper's ablation."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply
from openmobile_core.llm.prompts.functionality_extraction import ExtractedFunctionality
from openmobile_core.llm.prompts.task_synthesis import SynthesizedTask
from openmobile_core.ui.element import Bounds


@dataclass(frozen=True, slots=True)
class ReverseInput:
    """One recorded transition: the screen before (action area boxed in red), the action, the screen after."""

    app_name: str
    before_png: bytes
    after_png: bytes
    action_type: str
    target_label: str = ""
    action_bounds: Bounds | None = None
    before_title: str = ""
    after_title: str = ""
    after_elements: tuple[ExtractedFunctionality, ...] = ()
    app: str = ""  # the package
    seed: int | None = None  # the episode seed of the session that recorded the transition


class ReverseOut(Reply):
    low_level: str = Field(min_length=4)
    reasoning: str = ""
    task: str = Field(min_length=8)


SYSTEM = """You are a GUI data annotator. You are shown one recorded interaction on an Android phone: the screen before the action (the acted-on area is boxed in red), the action type, and the screen after it.

1. First infer the low-level instruction the interaction carried out, as one short imperative sentence (e.g. "Tap the 'Alarm' tab").
2. Then widen it into one high-level task a real user could ask for, that starts from the phone's home screen, needs several steps in this app, and includes every concrete value an executor needs (names, times, amounts, titles). It must be executable offline in this app and must not be a list of clicks.

Answer with one JSON object only, no markdown and no extra text:
{"low_level": "<the low-level instruction>", "reasoning": "<one sentence>", "task": "<the high-level task>"}"""


def _elements(elements: tuple[ExtractedFunctionality, ...]) -> str:
    lines = [f"  {i}. [{e.type}] {e.label}: {e.description}" for i, e in enumerate(elements, 1)]
    return "\n".join(lines) if lines else "  (none)"


class ReverseSynthesisPrompt(
    Prompt[ReverseInput, list[SynthesizedTask]],
    id="reverse_synthesis",
    version="1",
    role="generator",
    schema=ReverseOut,
):
    def format_input(self, inputs: ReverseInput) -> list[Message]:
        target = f" on '{inputs.target_label}'" if inputs.target_label else ""
        text = (
            f"App: {inputs.app_name}\nAction: {inputs.action_type}{target}\n"
            "The first image is the screen before (action area in red), the second the screen after.\n"
            f"Elements on the screen after ({len(inputs.after_elements)} items):\n{_elements(inputs.after_elements)}"
        )
        return [
            system(SYSTEM),
            user(ImagePart(inputs.before_png, mark=inputs.action_bounds), ImagePart(inputs.after_png), text),
        ]

    def format_output(self, parsed: ReverseOut, inputs: ReverseInput) -> list[SynthesizedTask]:
        reasoning = f"low-level: {' '.join(parsed.low_level.split())}"
        if parsed.reasoning.strip():
            reasoning += f"; {parsed.reasoning.strip()}"
        return [SynthesizedTask(reasoning=reasoning, task=" ".join(parsed.task.split()))]


REVERSE_SYNTHESIS = ReverseSynthesisPrompt()
