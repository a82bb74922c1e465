"""Backoff for model requests: exponential with jitter, and the server's Retry-After when it sends one."""

from __future__ import annotations

import email.utils
import random
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class RetryPolicy:
    """How long to wait before retry ``n`` (1-based); the attempt count itself is ``ModelConfig.max_retries``.

    Without Retry-After the wait is ``base_delay · 2^(n-1)`` capped at ``max_delay``, scaled by a
    random factor in ``[1 - jitter, 1]`` so that many workers hit by the same 429 burst spread out.
    A Retry-After (or OpenAI's ``retry-after-ms``) is honoured as given, up to ``max_retry_after``.
    """

    base_delay: float = 1.0
    max_delay: float = 60.0
    jitter: float = 0.5
    max_retry_after: float = 120.0

    def delay(self, retry: int, retry_after: float | None, rng: random.Random) -> float:
        if retry_after is not None:
            # A little jitter on top so that workers told the same instant don't return together.
            return min(max(retry_after, 0.0), self.max_retry_after) * (1 + 0.1 * rng.random())
        backoff = min(self.max_delay, self.base_delay * 2 ** max(retry - 1, 0))
        return backoff * (1 - self.jitter * rng.random())


def parse_retry_after(headers: Mapping[str, str] | None, now: float | None = None) -> float | None:
    """Seconds to wait per ``retry-after-ms`` or ``Retry-After`` (seconds or an HTTP date); None if absent."""
    if not headers:
        return None
    lowered = {str(k).lower(): str(v) for k, v in headers.items()}
    millis = lowered.get("retry-after-ms")
    if millis is not None:
        try:
            return max(float(millis) / 1000.0, 0.0)
        except ValueError:
            pass
    value = lowered.get("retry-after")
    if value is None:
        return None
    try:
        return max(float(value), 0.0)
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    current = time.time() if now is None else now
    return max(when.timestamp() - current, 0.0)


class Jitter:
    """A seeded random source shared by worker threads (``random.Random`` is not documented thread-safe)."""

    def __init__(self, seed: int = 0) -> None:
        self._rng = random.Random(seed)
        self._lock = threading.Lock()

    def delay(self, policy: RetryPolicy, retry: int, retry_after: float | None) -> float:
        with self._lock:
            return policy.delay(retry, retry_after, self._rng)
