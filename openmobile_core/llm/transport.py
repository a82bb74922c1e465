"""The one place that talks to litellm: a single HTTP exchange, its failure class, and its price.

litellm is imported lazily (it takes seconds), so offline runs never pay for it. Its own retries
are off (``num_retries=0`` and the OpenAI SDK's ``max_retries=0``): retrying is ``ModelCaller``'s job.
Its process-wide settings are applied by ``configure_litellm``, which the entry (CLI command, flow)
calls once before the first model call; this module changes no global state on import or on use.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Literal

from openmobile_core.llm.keys import ApiKey, Redactor
from openmobile_core.llm.retry import parse_retry_after

FailureKind = Literal["rate_limit", "timeout", "server", "client"]

_lock = threading.Lock()
_configured = False

# The entry sets this before litellm is imported (see ``configure_litellm``): otherwise the import
# fetches a cost map over the network, and prices (so recorded costs) would depend on the day.
LOCAL_COST_MAP_ENV = ("LITELLM_LOCAL_MODEL_COST_MAP", "True")


def litellm_module() -> Any:
    """litellm (imported on first use)."""
    import litellm

    return litellm


def configure_litellm() -> None:
    """Apply litellm's process-wide settings once: no debug banner, no message logging, drop the
    parameters a provider does not accept (e.g. temperature on reasoning models) rather than failing
    every call with a 400, and its loggers (which echo request details) at WARNING. Called by the
    entry, after it set ``LOCAL_COST_MAP_ENV`` in the process environment."""
    global _configured
    with _lock:
        if _configured:
            return
        litellm = litellm_module()
        litellm.suppress_debug_info = True
        litellm.turn_off_message_logging = True
        litellm.drop_params = True
        for name in ("LiteLLM", "LiteLLM Router", "LiteLLM Proxy"):
            logging.getLogger(name).setLevel(logging.WARNING)
        _configured = True


@dataclass(frozen=True, slots=True)
class Endpoint:
    """Where one role's requests go."""

    model: str
    api_base: str | None
    api_key: ApiKey | None = field(repr=False)
    timeout: float


@dataclass(frozen=True, slots=True)
class RawReply:
    text: str
    finish_reason: str | None
    tokens_in: int
    tokens_out: int
    latency_s: float


@dataclass(frozen=True, slots=True)
class Failure:
    kind: FailureKind
    status: int | None
    retry_after: float | None
    message: str  # already redacted

    @property
    def retryable(self) -> bool:
        return self.kind != "client"


class TransportFailure(Exception):
    def __init__(self, failure: Failure) -> None:
        super().__init__(failure.message)
        self.failure = failure


_COST_CACHE_SIZE = 4096


class LiteLLMTransport:
    """Sends one chat request through ``litellm.completion``."""

    def __init__(self, redact: Redactor | None = None) -> None:
        self.redact = redact or Redactor()
        # (model, tokens in, tokens out) → price: litellm's lookup takes milliseconds of GIL-held
        # time per call, and token counts repeat (same prompts, capped replies). Bounded.
        self._costs: dict[tuple[str, int, int], float | None] = {}

    def send(
        self, endpoint: Endpoint, messages: list[dict[str, Any]], *, temperature: float, max_tokens: int
    ) -> RawReply:
        litellm = litellm_module()
        kwargs: dict[str, Any] = {
            "model": endpoint.model,
            "messages": messages,
            "temperature": temperature,
            "max_tokens": max_tokens,
            "timeout": endpoint.timeout,
            "num_retries": 0,
            "max_retries": 0,
            "drop_params": True,
        }
        if endpoint.api_base:
            kwargs["api_base"] = endpoint.api_base
        if endpoint.api_key is not None:
            kwargs["api_key"] = endpoint.api_key.reveal()
        elif endpoint.api_base:
            # A custom endpoint without a configured key: send a placeholder rather than let litellm
            # pick up a provider key from the environment and hand it to a third-party server.
            kwargs["api_key"] = "EMPTY"
        started = time.monotonic()
        failure = None
        try:
            response = litellm.completion(**kwargs)
        except Exception as exc:  # classified and redacted below
            failure = self.classify(exc)
        if failure is not None:
            # Raised outside the except block so that no chained __context__ carries the
            # provider's unredacted message (which may echo the key) along with our error.
            raise TransportFailure(failure)
        latency = time.monotonic() - started
        try:
            choice = response.choices[0]
            text = choice.message.content or ""
            finish = getattr(choice, "finish_reason", None)
        except (AttributeError, IndexError, TypeError):
            raise TransportFailure(
                Failure("server", None, None, "the provider answered without a message choice")
            ) from None
        usage = getattr(response, "usage", None)
        tokens_in = int(getattr(usage, "prompt_tokens", 0) or 0)
        tokens_out = int(getattr(usage, "completion_tokens", 0) or 0)
        return RawReply(str(text), finish, tokens_in, tokens_out, latency)

    def classify(self, exc: BaseException) -> Failure:
        """Map a litellm exception to retry-or-not; only 429, timeouts, connection errors and 5xx retry."""
        litellm = litellm_module()
        status = getattr(exc, "status_code", None)
        status = status if isinstance(status, int) else None
        headers = getattr(exc, "litellm_response_headers", None)
        if headers is None:
            headers = getattr(getattr(exc, "response", None), "headers", None)
        message = self.redact(f"{type(exc).__name__}: {exc}")[:1000]
        kind: FailureKind
        if isinstance(exc, litellm.Timeout):
            kind = "timeout"
        elif isinstance(exc, litellm.RateLimitError) or status == 429:
            kind = "rate_limit"
        elif isinstance(exc, litellm.APIConnectionError | litellm.InternalServerError) or (
            status is not None and status >= 500
        ):
            kind = "server"
        elif status == 408:
            kind = "timeout"
        elif status is not None and 400 <= status < 500:
            kind = "client"
        elif isinstance(exc, litellm.APIError):
            kind = "server"  # no status: a broken or empty response body
        else:
            kind = "client"  # not an HTTP failure (bad arguments, unknown provider): won't heal
        retry_after = parse_retry_after(dict(headers.items())) if headers is not None else None
        return Failure(kind, status, retry_after, message)

    def cost(self, model: str, tokens_in: int, tokens_out: int) -> float | None:
        """USD from litellm's cost map for the configured model string; None when it has no price."""
        key = (model, tokens_in, tokens_out)
        if key in self._costs:
            return self._costs[key]
        litellm = litellm_module()
        try:
            cost_in, cost_out = litellm.cost_per_token(
                model=model, prompt_tokens=tokens_in, completion_tokens=tokens_out
            )
        except Exception:  # litellm raises several types for "not mapped"; all mean unknown
            price = None
        else:
            price = float(cost_in) + float(cost_out)
        if len(self._costs) >= _COST_CACHE_SIZE:
            self._costs.clear()  # crude but bounded; a miss only costs one lookup
        self._costs[key] = price
        return price
