"""The offline ``reasoning_rewrite``: a template over the step's own facts.

That no model wrote it is said by its producer (``offline:template`` on the step's ``rewrite_producer``,
and on the dataset card), not inside the text: the text becomes training targets, and a model trained
on a disclaimer would learn to emit it."""

from __future__ import annotations

import json
import re

from openmobile_core.llm.prompts.reasoning_rewrite import RewriteInput, RewrittenReasoning
from openmobile_core.ui.actions import Action

_HISTORY_SHOWN = 3
# The policy's own one-line description of its action (the Qwen3-VL reply's `Action: "…"` line).
_ACTION_LINE = re.compile(r'^Action:\s*"(.+)"\s*$', re.M)


def _action_phrase(action: Action) -> str:
    if action.type in ("click", "long_press"):
        verb = "click" if action.type == "click" else "long-press"
        return f"{verb} the element at grid point {list(action.coordinate or ())}"
    if action.type == "swipe":
        return f"swipe from grid point {list(action.coordinate or ())} to {list(action.coordinate2 or ())}"
    if action.type == "type":
        return f"type {json.dumps(action.text, ensure_ascii=False)} into the focused field"
    if action.type == "answer":
        return f"answer {json.dumps(action.text, ensure_ascii=False)}"
    if action.type == "system_button":
        return f"press the {action.button} button"
    if action.type == "wait":
        return "wait for the screen to change"
    return f"end the task reporting {action.status}"


def template_rewrite(inputs: RewriteInput) -> RewrittenReasoning:
    """Thinking and conclusion assembled from the instruction, the history, the monitor's reason and
    the policy's own thought — nothing is claimed about the screen that the step does not record."""
    action = _action_phrase(inputs.action)
    parts = [f"The task is: {inputs.instruction.strip()}"]
    if inputs.history:
        recent = "; ".join(inputs.history[-_HISTORY_SHOWN:])
        earlier = len(inputs.history) - min(len(inputs.history), _HISTORY_SHOWN)
        parts.append(
            f"{len(inputs.history)} steps have been taken so far"
            + (f" ({earlier} earlier ones not repeated here)" if earlier else "")
            + f", most recently: {recent}."
        )
    else:
        parts.append("No step has been taken yet; this is the first action of the episode.")
    if inputs.monitor_reason:
        parts.append(
            f"The previous action took the episode away from the goal ({inputs.monitor_reason.strip()}), "
            "so this step starts to recover from that deviation."
        )
    if inputs.original_thought.strip():
        parts.append(f"The acting policy's own reasoning at this step: {inputs.original_thought.strip()}")
    parts.append(f"The next action is to {action}.")
    # The conclusion is what later steps' history shows: the policy's own words for the action
    # (they name the element) when it gave them, else the action spelled out.
    said = _ACTION_LINE.search(inputs.raw_response or "")
    conclusion = f"{said.group(1).strip().rstrip('.')}." if said else f"I will {action}."
    return RewrittenReasoning(" ".join(parts), conclusion)


class TemplateRewriter:
    """The offline ``reasoning_rewrite``."""

    prompt_id = "reasoning_rewrite"
    name = "offline:template"

    def run(self, inputs: RewriteInput) -> RewrittenReasoning:
        return template_rewrite(inputs)
