"""Functionality decomposition for the coverage analysis: a task → the atomic functionalities it uses (paper §5.3)."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field, field_validator

from openmobile_core.llm.messages import Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply


@dataclass(frozen=True, slots=True)
class DecomposeInput:
    instruction: str
    app_hint: str = ""  # the app the task is known to run in (a synthetic task's), else empty


@dataclass(frozen=True, slots=True)
class Decomposition:
    """``app``: a short app kind (``calendar``, ``sms``, … or ``other``); ``functionalities``: short
    verb phrases, lower case, one per atomic functionality the task needs."""

    app: str
    functionalities: tuple[str, ...]


class DecompositionOut(Reply):
    app: str = "other"
    functionalities: list[str] = Field(min_length=1, max_length=12)

    @field_validator("functionalities")
    @classmethod
    def _phrases(cls, value: list[str]) -> list[str]:
        cleaned = [" ".join(v.split()).lower() for v in value if v and v.strip()]
        if not cleaned:
            raise ValueError("give at least one non-empty functionality")
        return cleaned


SYSTEM = """You analyse task instructions for a mobile GUI agent on an Android phone. Decompose the instruction into the atomic functionalities of the app that an agent must use to complete it: short verb phrases of 2-5 words, lower case, without the concrete values. Example: "Create a calendar event titled 'Team sync' for tomorrow at 10am" -> ["create calendar event", "set event date", "set event title", "set event start time"]. Also name the app kind, one of: calendar, clock, contacts, expense, markor, settings, sms, tasks, other.

Answer with one JSON object only, no markdown and no extra text:
{"app": "<app kind>", "functionalities": ["<verb phrase>", ...]}"""


class FunctionalityDecomposePrompt(
    Prompt[DecomposeInput, Decomposition],
    id="functionality_decompose",
    version="1",
    role="decomposer",
    schema=DecompositionOut,
):
    def format_input(self, inputs: DecomposeInput) -> list[Message]:
        text = f"Instruction: {inputs.instruction}"
        if inputs.app_hint:
            text += f"\nApp: {inputs.app_hint}"
        return [system(SYSTEM), user(text)]

    def format_output(self, parsed: DecompositionOut, inputs: DecomposeInput) -> Decomposition:
        seen = dict.fromkeys(parsed.functionalities)  # keep order, drop repeats
        return Decomposition(parsed.app.strip().lower() or "other", tuple(seen))


FUNCTIONALITY_DECOMPOSE = FunctionalityDecomposePrompt()
