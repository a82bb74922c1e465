"""Every prompt the factory sends, one module each, with an id and a version (part of the cache key)."""

from __future__ import annotations

from openmobile_core.errors import ConfigError
from openmobile_core.llm.prompts.base import Prompt
from openmobile_core.llm.prompts.functionality_decompose import FUNCTIONALITY_DECOMPOSE
from openmobile_core.llm.prompts.functionality_extraction import FUNCTIONALITY_EXTRACTION
from openmobile_core.llm.prompts.mobile_use_step import MOBILE_USE_STEP
from openmobile_core.llm.prompts.monitor import MONITOR
from openmobile_core.llm.prompts.ping import PING
from openmobile_core.llm.prompts.reasoning_rewrite import REASONING_REWRITE
from openmobile_core.llm.prompts.success_judge import SUCCESS_JUDGE
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING
from openmobile_core.llm.prompts.task_synthesis import TASK_SYNTHESIS
from openmobile_core.llm.prompts.text_input import TEXT_INPUT

PROMPTS: dict[str, Prompt] = {
    p.id: p
    for p in (
        FUNCTIONALITY_EXTRACTION,
        TASK_SYNTHESIS,
        TASK_SCORING,
        MONITOR,
        MOBILE_USE_STEP,
        REASONING_REWRITE,
        SUCCESS_JUDGE,
        TEXT_INPUT,
        PING,
        FUNCTIONALITY_DECOMPOSE,
    )
}


def get_prompt(prompt_id: str) -> Prompt:
    try:
        return PROMPTS[prompt_id]
    except KeyError:
        raise ConfigError(f"unknown prompt {prompt_id!r}; known: {', '.join(sorted(PROMPTS))}") from None


__all__ = [
    "FUNCTIONALITY_DECOMPOSE",
    "FUNCTIONALITY_EXTRACTION",
    "MOBILE_USE_STEP",
    "MONITOR",
    "PING",
    "PROMPTS",
    "REASONING_REWRITE",
    "SUCCESS_JUDGE",
    "TASK_SCORING",
    "TASK_SYNTHESIS",
    "TEXT_INPUT",
    "Prompt",
    "get_prompt",
]
