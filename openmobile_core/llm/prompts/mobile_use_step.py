"""One step of a phone-using policy in the Qwen3-VL ``mobile_use`` format: tool block, user turn, reply parsing.

The same builders make the rollout's requests (expert and learner) and the exported training
samples, so what a model is asked during rollout is exactly what a trained model is later shown:

    system_prompt()                       # the mobile_use tool block on the 0–999 grid
    user_text(instruction, history)       # "The user query: …\\nTask progress (…): Step 1: …; "
    assistant_text(thought, summary, action)   # 'Thought: …\\nAction: "…"\\n<tool_call>…</tool_call>'

``grid="qwen25vl"`` leaves room for Qwen2.5-VL's absolute pixels, where the resolution line states
the resized image size instead of 999x999.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel

from openmobile_core.errors import ActionError
from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply
from openmobile_core.llm.structured import OutputInvalid
from openmobile_core.ui.actions import ACTION_TYPES, BUTTONS, GRID_MAX, STATUSES, Action, format_tool_call
from openmobile_core.ui.actions import parse_tool_call as _parse_tool_call

Grid = Literal["qwen3vl", "qwen25vl"]

_ACTION_HELP = """The action to perform. The available actions are:
* `click`: Click the point on the screen with coordinate (x, y).
* `long_press`: Press the point on the screen with coordinate (x, y) for the given seconds.
* `swipe`: Swipe from the starting point with coordinate (x, y) to the end point with coordinate2 (x2, y2).
* `type`: Input the specified text into the activated input box.
* `answer`: Output the answer to the user's question.
* `system_button`: Press a system button.
* `wait`: Wait the given seconds for the change to happen.
* `terminate`: Terminate the current task and report its completion status."""

_RESPONSE_FORMAT = """# Response format

Response format for every step:
1) Thought: your reasoning about the current screen, the progress so far and the next move.
2) Action: one short imperative sentence describing the next operation, in double quotes.
3) A single <tool_call>...</tool_call> block containing only the JSON: {"name": "mobile_use", "arguments": <args-json-object>}.

Rules:
- Output exactly in the order: Thought, Action, <tool_call>.
- Call exactly one function per step.
- When the task is done, call terminate with status success; when it cannot be done, with status failure.
- For a question, give the answer with the answer action; it ends the task."""


def _resolution(size: tuple[int, int] | None, grid: Grid) -> tuple[str, str]:
    """The resolution line's WxH and the coordinate unit the descriptions name."""
    if grid == "qwen3vl":
        return f"{GRID_MAX}x{GRID_MAX}", f"on a 0-{GRID_MAX} grid over the screen"
    if grid == "qwen25vl":
        if size is None:
            raise ValueError("grid qwen25vl states the resized image size: pass size=(width, height)")
        return f"{size[0]}x{size[1]}", "in pixels of the screenshot"
    raise ValueError(f"unknown grid {grid!r}; expected qwen3vl or qwen25vl")


def tool_schema(size: tuple[int, int] | None = None, *, grid: Grid = "qwen3vl") -> dict[str, Any]:
    """The ``mobile_use`` function declaration (the action space of ``ui.actions``)."""
    resolution, unit = _resolution(size, grid)
    point = f"(x, y): the x (from the left edge) and y (from the top edge) coordinates, {unit}."
    description = (
        "Use a touchscreen to interact with a mobile device, and take screenshots.\n"
        "* This is an interface to a mobile device with touchscreen. You can perform actions like "
        "clicking, typing, swiping, etc.\n"
        "* Some applications may take time to start or process actions, so you may need to wait and "
        "take successive screenshots to see the results of your actions.\n"
        f"* The screen's resolution is {resolution}.\n"
        "* Make sure to click any buttons, links, icons, etc with the cursor tip in the center of the "
        "element. Don't click boxes on their edges unless asked."
    )
    properties: dict[str, Any] = {
        "action": {"description": _ACTION_HELP, "enum": list(ACTION_TYPES), "type": "string"},
        "coordinate": {
            "description": point
            + " Required only by `action=click`, `action=long_press` and `action=swipe`.",
            "type": "array",
        },
        "coordinate2": {"description": point + " Required only by `action=swipe`.", "type": "array"},
        "text": {"description": "Required only by `action=type` and `action=answer`.", "type": "string"},
        "time": {
            "description": "The seconds to wait or press. Required only by `action=long_press` and `action=wait`.",
            "type": "number",
        },
        "button": {
            "description": "Back returns to the previous screen, Home to the home screen, Menu opens the "
            "recent apps, Enter presses the enter key. Required only by `action=system_button`.",
            "enum": list(BUTTONS),
            "type": "string",
        },
        "status": {
            "description": "The status of the task. Required only by `action=terminate`.",
            "enum": list(STATUSES),
            "type": "string",
        },
    }
    return {
        "type": "function",
        "function": {
            "name": "mobile_use",
            "description": description,
            "parameters": {"properties": properties, "required": ["action"], "type": "object"},
        },
    }


def system_prompt(size: tuple[int, int] | None = None, *, grid: Grid = "qwen3vl") -> str:
    """The system turn: the tool block with the ``mobile_use`` declaration and the reply format."""
    tools = json.dumps(tool_schema(size, grid=grid), ensure_ascii=False)
    return (
        "You are a helpful assistant.\n\n"
        "# Tools\n\n"
        "You may call one or more functions to assist with the user query.\n\n"
        "You are provided with function signatures within <tools></tools> XML tags:\n"
        f"<tools>\n{tools}\n</tools>\n\n"
        "For each function call, return a json object with function name and arguments within "
        "<tool_call></tool_call> XML tags:\n"
        '<tool_call>\n{"name": <function-name>, "arguments": <args-json-object>}\n</tool_call>\n\n'
        + _RESPONSE_FORMAT
    )


def user_text(instruction: str, history: Sequence[str]) -> str:
    """The user turn's text: the query, then the steps done so far (no progress line on the first step)."""
    text = f"The user query: {instruction.strip()}"
    if history:
        steps = "".join(f"Step {i}: {h.strip()}; " for i, h in enumerate(history, 1))
        text += f"\nTask progress (You have done the following operation on the current device): {steps}"
    return text


def assistant_text(thought: str, summary: str, action: Action) -> str:
    """The reply a policy gives (and a trained model is taught): thought, quoted summary, tool call."""
    return f'Thought: {thought.strip()}\nAction: "{summary.strip()}"\n{format_tool_call(action)}'


def guidance_text(reason: str, summary: str = "") -> str:
    """What the expert taking over after a monitor's flag is told, appended to the user turn."""
    text = (
        "\n\nAnother agent was operating the device until now. A monitor reviewing its last action found "
        f"that it deviated from the task: {reason.strip()}"
    )
    if summary.strip():
        text += f"\nThe monitor's summary of the progress: {summary.strip()}"
    return text + (
        "\nYou take control now: recover from this failure (for example go back, undo a wrong entry or "
        "leave an unrelated screen) and continue towards completing the task."
    )


def describe_action(action: Action) -> str:
    """A short imperative line for an action, when a reply gives no summary of its own."""
    args = action.arguments()
    kind = args.pop("action")
    if kind == "system_button":
        return f"Press the {action.button} button"
    if kind == "terminate":
        return f"Terminate the task ({action.status})"
    if kind in ("type", "answer"):
        return f"{kind.capitalize()} {json.dumps(action.text, ensure_ascii=False)}"
    detail = ", ".join(f"{k} {v}" for k, v in args.items())
    return f"{kind.replace('_', ' ').capitalize()}" + (f" at {detail}" if detail else "")


@dataclass(frozen=True, slots=True)
class StepInput:
    """One step's context: the screen (PNG and its pixel size), the instruction, the history of
    summaries, and on an intervention the monitor's analysis (``guidance``)."""

    instruction: str
    history: tuple[str, ...]
    screenshot_png: bytes
    size: tuple[int, int]
    guidance: str = ""
    guidance_summary: str = ""


@dataclass(frozen=True, slots=True)
class StepOutput:
    thought: str
    summary: str
    action: Action
    raw: str


class ToolCallOut(Reply):
    """The JSON inside the reply's ``<tool_call>`` (the rest of the reply is text, parsed apart)."""

    name: Literal["mobile_use"]
    arguments: dict[str, Any]


_THOUGHT = re.compile(r"Thought:\s*(.*?)\s*(?=\n\s*Action:|<tool_call>|$)", re.DOTALL | re.IGNORECASE)
_ACTION = re.compile(r"\n\s*Action:\s*(.*?)\s*(?=<tool_call>|$)", re.DOTALL | re.IGNORECASE)
FORMAT_REMINDER = (
    'Reply in the format:\nThought: <reasoning>\nAction: "<one short sentence>"\n'
    '<tool_call>\n{"name": "mobile_use", "arguments": {...}}\n</tool_call>'
)


def parse_step(text: str) -> tuple[str, str, Action]:
    """(thought, summary, action) from a reply; ``OutputInvalid`` says what is missing or wrong."""
    if not text or not text.strip():
        raise OutputInvalid("the reply was empty")
    try:
        action = _parse_tool_call(text)
    except ActionError as exc:
        raise OutputInvalid(str(exc)) from None
    thought_match = _THOUGHT.search(text)
    thought = " ".join(thought_match.group(1).split()) if thought_match else ""
    if not thought:
        raise OutputInvalid("the reply has no Thought before the tool call")
    action_match = _ACTION.search(text)
    summary = action_match.group(1).strip() if action_match else ""
    if len(summary) >= 2 and summary[0] == summary[-1] == '"':
        summary = summary[1:-1]  # one pair only: a summary may itself end in a quoted value
    return thought, " ".join(summary.split()) or describe_action(action), action


class MobileUseStepPrompt(
    Prompt[StepInput, StepOutput], id="mobile_use_step", version="1", role="expert", schema=ToolCallOut
):
    def format_input(self, inputs: StepInput) -> list[Message]:
        text = user_text(inputs.instruction, inputs.history)
        if inputs.guidance:
            text += guidance_text(inputs.guidance, inputs.guidance_summary)
        return [system(system_prompt()), user(text, ImagePart(inputs.screenshot_png))]

    def format_output(self, parsed: BaseModel, inputs: StepInput) -> StepOutput:
        # The reply is text around a tool call, not one JSON object: parse() reads it whole.
        raise TypeError("mobile_use_step replies are parsed by MOBILE_USE_STEP.parse, not from JSON")

    def parse(self, text: str, inputs: StepInput) -> StepOutput:
        thought, summary, action = parse_step(text)
        return StepOutput(thought, summary, action, text.strip())

    def reask(self, problem: str) -> Message:
        return user(
            f"Your previous reply could not be used: {problem}\n"
            "Reply again for the same screen with exactly one Thought, one Action and one tool call. "
            + FORMAT_REMINDER
        )


MOBILE_USE_STEP = MobileUseStepPrompt()
