"""The model layer: one client over litellm (the only importer of it), prompts, cache, costs, offline backend.

Importing this package does not import litellm; the first model-backed call does.
"""

from openmobile_core.llm.caller import CallInfo, UsageStats
from openmobile_core.llm.client import CallResult, ModelClient, Outcome
from openmobile_core.llm.images import draw_action_box, png_data_url, prepare_png
from openmobile_core.llm.keys import ApiKey, resolve_api_keys
from openmobile_core.llm.messages import ImagePart, Message, TextPart, assistant, system, user
from openmobile_core.llm.offline import OfflineBackend, OfflineRole, default_offline_backend
from openmobile_core.llm.prompts import PROMPTS, Prompt, get_prompt
from openmobile_core.llm.retry import RetryPolicy
from openmobile_core.llm.structured import OutputInvalid, extract_json

__all__ = [
    "PROMPTS",
    "ApiKey",
    "CallInfo",
    "CallResult",
    "ImagePart",
    "Message",
    "ModelClient",
    "OfflineBackend",
    "OfflineRole",
    "Outcome",
    "OutputInvalid",
    "Prompt",
    "RetryPolicy",
    "TextPart",
    "UsageStats",
    "assistant",
    "default_offline_backend",
    "draw_action_box",
    "extract_json",
    "get_prompt",
    "png_data_url",
    "prepare_png",
    "resolve_api_keys",
    "system",
    "user",
]
