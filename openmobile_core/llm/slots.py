"""Cross-process slots around model requests: the limit name of an endpoint and the slot hook type.

The core never imports Prefect: an entry that runs flows in several processes injects a ``Slot``
(``tasks/runtime.py`` passes Prefect's ``concurrency(name, strict=True)``) and the caller holds it
around each real HTTP request to that endpoint, next to the process-wide semaphore. Offline roles
make no request and take no slot.
"""

from __future__ import annotations

import contextlib
import hashlib
import re
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager

from openmobile_core.config import ROLES, ModelsConfig

# limit name → a context manager held while one request to that endpoint is in flight.
Slot = Callable[[str], AbstractContextManager[None]]

_MAX_NAME = 80


@contextlib.contextmanager
def no_slot(name: str) -> Iterator[None]:
    """The default: no bound beyond the process's own semaphore."""
    yield


def model_limit_name(model: str, api_base: str | None) -> str:
    """``model-<slug>`` of one endpoint (model + api_base), e.g. ``gemini/gemini-2.5-pro`` →
    ``model-gemini-gemini-2-5-pro``; ``hosted_vllm/qwen`` at ``http://gpu-1:8000/v1`` →
    ``model-hosted-vllm-qwen-http-gpu-1-8000-v1``. Long names keep a prefix and a hash suffix so two
    endpoints never share a name."""
    text = model + (f" {api_base}" if api_base else "")
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "endpoint"
    name = f"model-{slug}"
    if len(name) > _MAX_NAME:
        digest = hashlib.sha256(text.encode()).hexdigest()[:10]
        name = f"{name[: _MAX_NAME - 11].rstrip('-')}-{digest}"
    return name


def endpoint_limits(models: ModelsConfig) -> dict[str, int]:
    """``model-<slug>`` → slots for every configured model endpoint: roles sharing an endpoint share
    its budget and the strictest ``max_concurrency`` wins (as the process semaphore does)."""
    limits: dict[str, int] = {}
    for role in ROLES:
        cfg = models.role(role)
        if not cfg.is_offline:
            name = model_limit_name(cfg.model, cfg.api_base)
            limits[name] = min(limits.get(name, cfg.max_concurrency), cfg.max_concurrency)
    return limits
