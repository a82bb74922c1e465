"""A synthesized task's machine-checkable goal: the instruction and the app's checker vocabulary in,
checks from that vocabulary (plus the expected answer of a question) or ``unverifiable`` out — ours."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from pydantic import Field, model_validator

from openmobile_core.llm.messages import Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply


@dataclass(frozen=True, slots=True)
class GoalInput:
    """One task and what the goal may be made of: the vocabulary (``CheckerSpec.to_dict()`` each) and the
    entities present on the phone the task starts from (``{"contact": [["Ava Chen"], …]}``)."""

    instruction: str
    app: str
    app_label: str
    vocabulary: tuple[dict[str, Any], ...]
    entities: dict[str, list[list[Any]]]


@dataclass(frozen=True, slots=True)
class ProposedCheck:
    name: str
    args: tuple[Any, ...] = ()


@dataclass(frozen=True, slots=True)
class ProposedGoal:
    """The reply as a record; not validated against the phone yet (``synthesis.goals`` does that)."""

    checks: tuple[ProposedCheck, ...] = ()
    answer: str | None = None
    unverifiable: bool = False
    reason: str = ""


class CheckOut(Reply):
    name: str = Field(min_length=1)
    args: list[Any] | dict[str, Any] = Field(default_factory=list)


class GoalOut(Reply):
    checks: list[CheckOut] = Field(default_factory=list)
    answer: str | int | float | None = None
    unverifiable: bool = False
    reason: str = ""

    @model_validator(mode="after")
    def _something(self) -> GoalOut:
        if not self.unverifiable and not self.checks and self.answer is None:
            raise ValueError('give "checks", an "answer", or {"unverifiable": true, "reason": "..."}')
        return self


SYSTEM = """You turn a task instruction for an Android app into a machine-checkable goal.

The phone can evaluate named predicates ("checkers") over the app's data after the task was carried out. You get the app's checker vocabulary: each checker's name, a one-line description and its positional parameters with their types (str; int; float; bool; date = an ISO "YYYY-MM-DD" string; str_list = a list of strings; choice = exactly one of the listed values). Some parameters name an existing entity (a contact, a file, an alarm …); you also get the entities present on the phone when the task starts.

Reply with JSON only:
- For an action task: {"checks": [{"name": "<checker>", "args": [<arguments in parameter order>]}, ...]} — every check must hold once the task is done, and together they must capture the task's intent (not hold before it).
- For a question-answering task: also "answer": the expected answer as a short string (you may add checks for any changes the task also asks for).
- When no combination of the checkers can verify the task: {"unverifiable": true, "reason": "..."}.
Use only checker names from the vocabulary and only entity names that exist, unless the task creates them."""


def _user_text(inputs: GoalInput) -> str:
    return "\n".join(
        [
            f"App: {inputs.app_label} ({inputs.app})",
            f"Task: {inputs.instruction}",
            "",
            "Checker vocabulary:",
            json.dumps(list(inputs.vocabulary), ensure_ascii=False),
            "",
            "Entities on the phone when the task starts:",
            json.dumps(inputs.entities, ensure_ascii=False),
        ]
    )


def _positional(check: CheckOut, vocabulary: tuple[dict[str, Any], ...]) -> tuple[Any, ...]:
    """Arguments given by parameter name are put in the vocabulary's order (unknown names kept last)."""
    if isinstance(check.args, list):
        return tuple(check.args)
    spec = next((c for c in vocabulary if c.get("name") == check.name), None)
    names = [p["name"] for p in spec["params"]] if spec else []
    ordered = [check.args[n] for n in names if n in check.args]
    return tuple(ordered + [v for k, v in check.args.items() if k not in names])


class TaskGoalPrompt(
    Prompt[GoalInput, ProposedGoal], id="task_goal", version="1", role="goal", schema=GoalOut
):
    def format_input(self, inputs: GoalInput) -> list[Message]:
        return [system(SYSTEM), user(_user_text(inputs))]

    def format_output(self, parsed: GoalOut, inputs: GoalInput) -> ProposedGoal:
        if parsed.unverifiable:
            return ProposedGoal(unverifiable=True, reason=parsed.reason.strip() or "the model gave no reason")
        checks = tuple(
            ProposedCheck(c.name.strip(), _positional(c, inputs.vocabulary)) for c in parsed.checks
        )
        answer = None if parsed.answer is None else str(parsed.answer).strip()
        return ProposedGoal(checks=checks, answer=answer, reason=parsed.reason.strip())


TASK_GOAL = TaskGoalPrompt()
