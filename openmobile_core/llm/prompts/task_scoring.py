"""Task scoring for the quality filter: complexity, clarity, reasonableness on 1–5 (ours, per paper §B)."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from openmobile_core.llm.messages import Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply, numbered


@dataclass(frozen=True, slots=True)
class ScoringInput:
    app_name: str
    task: str
    functionalities: tuple[str, ...] = ()  # descriptions the task was synthesized from (context)
    # What the synthesis stage knows of the task's goal, for the offline judge's "checkable goal"
    # rule (the model judges the wording, as in the paper; these are not sent to it): whether the
    # phone can check the outcome (None: not known), and how many state checks the goal has.
    goal_checkable: bool | None = None
    goal_checks: int = 0


@dataclass(frozen=True, slots=True)
class TaskScores:
    complexity: int
    clarity: int
    reasonableness: int
    reason: str

    @property
    def total(self) -> int:
        return self.complexity + self.clarity + self.reasonableness


class ScoresOut(Reply):
    complexity: int = Field(ge=1, le=5)
    clarity: int = Field(ge=1, le=5)
    reasonableness: int = Field(ge=1, le=5)
    reason: str = ""


SYSTEM = """You review task instructions for a mobile GUI agent running on an Android phone with no network connection. Each instruction starts from the phone's home screen. Score the instruction on three criteria, each an integer from 1 (worst) to 5 (best):

- complexity: how many distinct steps, screens and sub-goals it takes. 1 = a single tap; 3 = a few steps on one or two screens; 5 = a long-range task that combines several functionalities or screens.
- clarity: whether an executor knows exactly what to do and when it is done. Concrete values (names, dates, times, amounts, titles) raise it; vague verbs such as "manage" or "check", conditions such as "if necessary", or missing details lower it. A question-answering task must say how to format the answer.
- reasonableness: whether the task is executable in this app offline and makes sense to a real user. Tasks needing internet, login or data that does not exist, tasks bound to a temporary state such as a popup, and step-by-step click lists lower it.

Answer with one JSON object only, no markdown and no extra text:
{"complexity": <1-5>, "clarity": <1-5>, "reasonableness": <1-5>, "reason": "<one sentence>"}"""


class TaskScoringPrompt(
    Prompt[ScoringInput, TaskScores], id="task_scoring", version="1", role="judge", schema=ScoresOut
):
    def format_input(self, inputs: ScoringInput) -> list[Message]:
        text = f"App: {inputs.app_name}\nInstruction: {inputs.task}"
        if inputs.functionalities:
            text += "\n\nFunctionalities known in this app:\n" + numbered(inputs.functionalities)
        return [system(SYSTEM), user(text)]

    def format_output(self, parsed: ScoresOut, inputs: ScoringInput) -> TaskScores:
        return TaskScores(parsed.complexity, parsed.clarity, parsed.reasonableness, parsed.reason.strip())


TASK_SCORING = TaskScoringPrompt()
