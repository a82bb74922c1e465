"""Offline ``reverse_synthesis``: a template baseline, labelled ``offline:reverse-templater``.

It does what OS-Genesis's reverse synthesis does with a model, without one: the low-level
instruction is read off the recorded action (its type and the acted-on label), and the high-level
task widens it to the screen the action led to plus the controls and data seen there. It invents no
values, so its tasks are only as concrete as the recorded screens; it is a baseline to compare the
memory strategy against, never presented as model output.
"""

from __future__ import annotations

from openmobile_core.llm.prompts.reverse_synthesis import ReverseInput
from openmobile_core.llm.prompts.task_synthesis import SynthesizedTask

_VERBS = {
    "click": "Tap",
    "long_press": "Long-press",
    "type": "Type into",
    "swipe": "Scroll",
    "scroll": "Scroll",
}


def _quoted(label: str) -> str:
    return f"'{label.strip()}'" if label.strip() else "the highlighted control"


def reverse_task(inputs: ReverseInput) -> list[SynthesizedTask]:
    verb = _VERBS.get(inputs.action_type, "Use")
    where = inputs.before_title or inputs.app_name
    low = f"{verb} {_quoted(inputs.target_label)} on the {where} screen"
    target = (inputs.target_label or "").strip().lower()
    controls = [
        e.label.strip()
        for e in inputs.after_elements
        if e.type == "functionality" and e.label.strip() and e.label.strip().lower() != target
    ]
    data = [e.label.strip() for e in inputs.after_elements if e.type == "data" and e.label.strip()]
    after = inputs.after_title or "next"
    task = f"In {inputs.app_name}, open the {after} screen"
    if controls:
        task += f" and use {_quoted(controls[0])}"
        if len(controls) > 1:
            task += f", then {_quoted(controls[1])}"
    if data:
        task += f", and report what it shows for {_quoted(data[0])}. Answer with the text only"
    reasoning = f"low-level: {low}; widened to the screen it leads to (offline template)"
    return [SynthesizedTask(reasoning=reasoning, task=task + ".")]


class ReverseTemplater:
    """The offline ``reverse_synthesis``."""

    prompt_id = "reverse_synthesis"
    name = "offline:reverse-templater"

    def run(self, inputs: ReverseInput) -> list[SynthesizedTask]:
        return reverse_task(inputs)
