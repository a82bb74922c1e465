"""The error-intervention monitor: has the learner's last action taken it off course? (ours, per paper §B)."""

from __future__ import annotations

from dataclasses import dataclass

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply, history_block


@dataclass(frozen=True, slots=True)
class MonitorInput:
    """The instruction, the action history and the last two screenshots (before and after the last action)."""

    instruction: str
    history: tuple[str, ...]
    current_png: bytes
    previous_png: bytes | None = None
    app_name: str = ""


@dataclass(frozen=True, slots=True)
class MonitorVerdict:
    deviated: bool
    reason: str
    summary: str  # progress so far, handed to the expert when it takes over


class VerdictOut(Reply):
    deviated: bool  # pydantic's lax bool also takes "yes"/"no"
    reason: str
    summary: str = ""


SYSTEM = """You monitor a GUI agent that is carrying out a task on an Android phone. You see the task instruction, the history of the agent's actions, and the last two screenshots: the screen before the agent's most recent action and the screen after it.

Decide whether the most recent action has made the agent deviate from the task objective. An agent has deviated when it opened an unrelated app or screen, entered wrong values, undid progress, is repeating actions without effect, or is stuck in a loop. It has not deviated when its action is a reasonable step towards the goal, even if it is not the shortest path, or when the action had no visible effect only once.

Answer with one JSON object only, no markdown and no extra text:
{"deviated": true or false, "reason": "<what went wrong, or why the action is fine>", "summary": "<what has been achieved so far and what remains to do>"}"""


class MonitorPrompt(
    Prompt[MonitorInput, MonitorVerdict], id="monitor", version="1", role="monitor", schema=VerdictOut
):
    def format_input(self, inputs: MonitorInput) -> list[Message]:
        text = (
            f"App: {inputs.app_name}\n" if inputs.app_name else ""
        ) + f"Task instruction: {inputs.instruction}\n\nAction history:\n{history_block(inputs.history)}\n\n"
        if inputs.previous_png is not None:
            text += "The first image is the screen before the most recent action; the second is the screen after it."
            return [system(SYSTEM), user(ImagePart(inputs.previous_png), ImagePart(inputs.current_png), text)]
        text += "The image is the current screen (there is no earlier screenshot)."
        return [system(SYSTEM), user(ImagePart(inputs.current_png), text)]

    def format_output(self, parsed: VerdictOut, inputs: MonitorInput) -> MonitorVerdict:
        return MonitorVerdict(parsed.deviated, parsed.reason.strip(), parsed.summary.strip())


MONITOR = MonitorPrompt()
