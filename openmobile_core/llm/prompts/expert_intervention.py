"""The expert taking over after the monitor flagged a deviation, given the monitor's analysis (ours, per paper §B)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import Field

from openmobile_core.errors import ActionError
from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply, history_block
from openmobile_core.llm.structured import OutputInvalid
from openmobile_core.ui.actions import Action

ACTION_SPACE = """Actions (coordinates are [x, y] on a 0-999 grid over the screen: [0, 0] is the top-left corner, [999, 999] the bottom-right):
- {"action": "click", "coordinate": [x, y]}
- {"action": "long_press", "coordinate": [x, y], "time": seconds}
- {"action": "swipe", "coordinate": [x, y], "coordinate2": [x2, y2]}
- {"action": "type", "text": "..."}  (types into the focused field)
- {"action": "system_button", "button": "Back" | "Home" | "Menu" | "Enter"}
- {"action": "wait", "time": seconds}
- {"action": "answer", "text": "..."}  (the answer to a question-answering task)
- {"action": "terminate", "status": "success" | "failure"}"""


@dataclass(frozen=True, slots=True)
class InterventionInput:
    instruction: str
    history: tuple[str, ...]
    screenshot_png: bytes
    monitor_reason: str
    monitor_summary: str = ""
    app_name: str = ""


@dataclass(frozen=True, slots=True)
class ExpertStep:
    thought: str
    action: Action


class StepOut(Reply):
    thought: str = Field(min_length=1)
    action: dict[str, Any]


SYSTEM = f"""You are an expert operator of Android phones. Another agent was carrying out a task and a monitor has found that it deviated from the goal. You now take control: understand the failure the monitor describes, recover from it (for example go back, undo a wrong entry, or leave an unrelated screen), and continue towards completing the task. Take one action at a time.

{ACTION_SPACE}

Answer with one JSON object only, no markdown and no extra text:
{{"thought": "<your reasoning about the current screen, the failure and the next step>", "action": {{...one action from the list above...}}}}"""


class ExpertInterventionPrompt(
    Prompt[InterventionInput, ExpertStep],
    id="expert_intervention",
    version="1",
    role="expert",
    schema=StepOut,
):
    def format_input(self, inputs: InterventionInput) -> list[Message]:
        text = (
            (f"App: {inputs.app_name}\n" if inputs.app_name else "")
            + f"Task instruction: {inputs.instruction}\n\n"
            + f"Action history so far:\n{history_block(inputs.history)}\n\n"
            + f"Monitor's analysis of the deviation: {inputs.monitor_reason}\n"
            + (
                f"Monitor's summary of the progress: {inputs.monitor_summary}\n"
                if inputs.monitor_summary
                else ""
            )
            + "\nThe image is the current screen. Decide the next action."
        )
        return [system(SYSTEM), user(ImagePart(inputs.screenshot_png), text)]

    def format_output(self, parsed: StepOut, inputs: InterventionInput) -> ExpertStep:
        try:
            action = Action.from_arguments(parsed.action)
        except ActionError as exc:
            raise OutputInvalid(f"the action is not valid: {exc}") from None
        return ExpertStep(parsed.thought.strip(), action)


EXPERT_INTERVENTION = ExpertInterventionPrompt()
