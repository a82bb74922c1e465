"""Embeddings through ``litellm.embedding`` (any provider litellm supports), as an ``EmbedFn``."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from openmobile_core.errors import ModelRequestError
from openmobile_core.llm.keys import ApiKey, Redactor
from openmobile_core.llm.transport import LiteLLMTransport, litellm_module


def litellm_embed_fn(
    model: str, *, api_base: str | None = None, api_key: ApiKey | None = None, timeout: float = 60.0
) -> Callable[[list[str]], Sequence[Sequence[float]]]:
    """``fn(texts) -> vectors`` for one litellm embedding model; failures are typed (transient for
    429, timeouts, connection errors and 5xx), and the key never appears in an error message."""
    redactor = Redactor([api_key.reveal()] if api_key is not None else [])
    transport = LiteLLMTransport(redactor)

    def embed(texts: list[str]) -> Sequence[Sequence[float]]:
        litellm = litellm_module()
        kwargs = {"model": model, "input": list(texts), "timeout": timeout, "num_retries": 0}
        if api_base:
            kwargs["api_base"] = api_base
        # A custom endpoint needs some key; providers read theirs from the env var in the config.
        kwargs["api_key"] = api_key.reveal() if api_key is not None else ("EMPTY" if api_base else None)
        try:
            response = litellm.embedding(**kwargs)
        except Exception as exc:
            failure = transport.classify(exc)
            raise ModelRequestError(
                f"embedding call to {model} failed: {failure.message}",
                transient=failure.retryable,
                status_code=failure.status,
            ) from None
        rows = sorted(response.data, key=lambda d: d["index"])
        return [row["embedding"] for row in rows]

    return embed
