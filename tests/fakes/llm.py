"""Helpers for model-layer tests: model configs pointing at the fake server, fast retries, responders."""

from __future__ import annotations

import json
import re

from openmobile_core.config import ModelConfig, ModelsConfig
from openmobile_core.llm.retry import RetryPolicy
from tests.fakes.openai_server import RecordedRequest

# Milliseconds, not seconds: the retry logic is what is under test, not patience.
FAST_RETRY = RetryPolicy(base_delay=0.005, max_delay=0.05, max_retry_after=2.0)


def fake_models(
    base_url: str,
    roles: tuple[str, ...] = ("judge",),
    model: str = "openai/gpt-4o-mini",
    **overrides: object,
) -> ModelsConfig:
    """A models section whose ``roles`` call the fake server (others stay offline)."""
    cfg = ModelConfig(
        **{
            "model": model,
            "api_base": base_url,
            "timeout": 5.0,
            "max_concurrency": 16,
            "max_retries": 5,
            "reasks": 2,
            **overrides,
        }
    )
    return ModelsConfig(**dict.fromkeys(roles, cfg))


def scores_reply(request: RecordedRequest) -> str:
    """A valid task_scoring answer whose numbers depend on the instruction (so replies differ)."""
    match = re.search(r"Instruction: (.*)", request.text())
    n = len(match.group(1)) if match else 0
    return json.dumps({"complexity": 1 + n % 5, "clarity": 4, "reasonableness": 5, "reason": f"len {n}"})


def elements_reply(request: RecordedRequest) -> str:
    return json.dumps(
        [
            {
                "type": "functionality",
                "label": "Wi-Fi",
                "description": "Toggles Wi-Fi in Settings > Network.",
            },
            {"type": "data", "label": "Home network", "description": "The saved network's name."},
        ]
    )
