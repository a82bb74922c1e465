"""One LLaMA-Factory sharegpt sample per kept step: system = the ``mobile_use`` tool block, user =
the query, the task progress and the screenshot(s), assistant = Thought / Action / tool call.

The prompt text comes from ``llm.prompts.mobile_use_step``, the builders the rollout's model policy
sends, so a model is trained on exactly what it is later asked. Qwen2.5-VL samples differ only in
the resolution line (the smart_resize'd size) and the tool call's coordinates (pixels of that image).
"""

from __future__ import annotations

import json
from typing import Any

from openmobile_core.export.coords import qwen25_arguments, resized_size
from openmobile_core.export.select import Selected, history_line, reasoning
from openmobile_core.llm.prompts.mobile_use_step import assistant_text, system_prompt, user_text
from openmobile_core.ui.actions import format_tool_call

IMAGE_TAG = "<image>"

# LLaMA-Factory's sharegpt column and tag names, as dataset_info.json declares them.
TAGS = {
    "role_tag": "role",
    "content_tag": "content",
    "user_tag": "user",
    "assistant_tag": "assistant",
    "system_tag": "system",
}


def image_tags(messages: list[dict[str, str]]) -> int:
    return sum(m["content"].count(IMAGE_TAG) for m in messages)


def _assistant(thought: str, conclusion: str, sel: Selected, index: int, model_format: str) -> str:
    step = sel.steps[index]
    text = assistant_text(thought, conclusion, step.action)
    if model_format == "qwen3vl":
        return text
    grid_call = format_tool_call(step.action)
    if grid_call not in text:
        raise ValueError("assistant_text no longer embeds format_tool_call's block; update the export")
    body = {"name": "mobile_use", "arguments": qwen25_arguments(step.action, step.screen_size)}
    return text.replace(grid_call, f"<tool_call>\n{json.dumps(body, ensure_ascii=False)}\n</tool_call>")


def build_sample(
    sel: Selected,
    index: int,
    image_paths: list[str],
    *,
    model_format: str,
    use_rewritten: bool,
) -> dict[str, Any]:
    """The sample for step ``index`` of ``sel``; ``image_paths`` are the screenshots it shows, oldest
    first, the step's own last. The history holds every earlier step, the learner's included."""
    step = sel.steps[index]
    history = [history_line(s, use_rewritten) for s in sel.steps[:index]]
    size = step.screen_size if model_format == "qwen3vl" else resized_size(step.screen_size)
    thought, conclusion = reasoning(step, use_rewritten)
    user = user_text(sel.trajectory.instruction, history)
    if len(image_paths) > 1:
        user += f"\nPrevious screenshots, oldest first: {IMAGE_TAG * (len(image_paths) - 1)}\nCurrent screenshot: "
    messages = [
        {"role": "system", "content": system_prompt(size, grid=model_format)},
        {"role": "user", "content": user + IMAGE_TAG},
        {"role": "assistant", "content": _assistant(thought, conclusion, sel, index, model_format)},
    ]
    return {"id": f"{sel.trajectory.id}-{index}", "messages": messages, "images": list(image_paths)}


def dataset_info(name: str, files: dict[str, str]) -> dict[str, Any]:
    """``dataset_info.json``: one entry ``<name>_<split>`` per split file."""
    return {
        f"{name}_{split}": {
            "file_name": file_name,
            "formatting": "sharegpt",
            "columns": {"messages": "messages", "images": "images"},
            "tags": dict(TAGS),
        }
        for split, file_name in files.items()
    }
