"""One logical model call: cache lookup, bounded concurrency, retries with backoff, re-asks, the ledger row.

Concurrency design (one, used everywhere): callers are threads — stage code, Prefect task threads,
or ``ModelClient.map``'s pool — and each (model, api_base) has one process-wide
``BoundedSemaphore`` sized by ``max_concurrency``, held only while an HTTP request is in flight,
never while backing off. Across processes, an injected ``Slot`` (``llm/slots.py``) is held inside it.

Over 400 lines on purpose: the call's steps share one state (attempt, cache key, ledger row) and
read top to bottom as one path.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from openmobile_core.config import ROLES, ModelConfig, ModelsConfig
from openmobile_core.errors import (
    ConfigError,
    ModelClientError,
    ModelOutputError,
    ModelRateLimitError,
    ModelRequestError,
    ModelServerError,
    ModelTimeoutError,
)
from openmobile_core.llm.keys import ApiKey, Redactor, install_log_redaction
from openmobile_core.llm.ledger import Ledger
from openmobile_core.llm.messages import Message, request_hash, to_wire
from openmobile_core.llm.retry import Jitter, RetryPolicy
from openmobile_core.llm.slots import Slot, model_limit_name, no_slot
from openmobile_core.llm.structured import OutputInvalid, reask_message
from openmobile_core.llm.transport import Endpoint, Failure, LiteLLMTransport, RawReply, TransportFailure
from openmobile_core.store.llm_calls import CallStatus, LlmCallRecord, LlmCallRepo
from openmobile_core.store.records.producer import Producer

log = logging.getLogger("openmobile_core.llm")

_ERRORS: dict[str, type[ModelRequestError]] = {
    "rate_limit": ModelRateLimitError,
    "timeout": ModelTimeoutError,
    "server": ModelServerError,
    "client": ModelClientError,
}


@dataclass(frozen=True, slots=True)
class CallContext:
    role: str
    prompt_id: str | None = None
    prompt_version: str | None = None
    run_id: str | None = None
    shard_id: str | None = None


@dataclass(frozen=True, slots=True)
class CallInfo:
    """What a call cost and how it went; a cache hit costs nothing and sends nothing."""

    role: str
    model: str
    prompt_id: str | None
    prompt_version: str | None
    request_hash: str
    cached: bool
    tokens_in: int
    tokens_out: int
    cost: float | None
    latency_s: float
    attempts: int
    reasks: int
    offline: bool = False  # answered by the offline backend, not a model
    call_id: str | None = None  # the llm_calls row (the original one on a cache hit); None: no ledger
    original_cost: float | None = None  # on a cache hit: what the reply cost when it was paid for

    @property
    def cost_known(self) -> bool:
        return self.cost is not None

    @property
    def output_cost(self) -> float | None:
        """What producing this output cost: ``cost``, or the original call's on a cache hit (``cost``
        is what this call paid: 0). Stored output records this, so a rerun that reuses a cached
        reply stores the cost an uninterrupted run would."""
        return self.original_cost if self.cached else self.cost

    @property
    def producer(self) -> Producer:
        """Who produced this call's output, to store next to it."""
        return Producer(
            "offline" if self.offline else "model",
            self.model,
            self.prompt_id or "",
            self.prompt_version or "",
            self.call_id,
        )


@dataclass(frozen=True, slots=True)
class UsageStats:
    calls: int = 0
    cache_hits: int = 0
    http_requests: int = 0
    retries: int = 0
    reasks: int = 0
    failures: int = 0
    offline_calls: int = 0


class _Counters:
    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._values = dict.fromkeys(UsageStats.__dataclass_fields__, 0)

    def add(self, name: str, n: int = 1) -> None:
        with self._lock:
            self._values[name] += n

    def snapshot(self) -> UsageStats:
        with self._lock:
            return UsageStats(**self._values)


@dataclass
class _Tally:
    attempts: int = 0
    reasks: int = 0
    tokens_in: int = 0
    tokens_out: int = 0

    def add(self, reply: RawReply) -> None:
        self.tokens_in += reply.tokens_in
        self.tokens_out += reply.tokens_out


_endpoint_semaphores: dict[tuple[str, str | None], threading.BoundedSemaphore] = {}
_endpoint_lock = threading.Lock()


def endpoint_semaphore(key: tuple[str, str | None], limit: int) -> threading.BoundedSemaphore:
    """The process-wide in-flight bound of one (model, api_base).

    Process-wide, not per client, because each Prefect task may build its own client: the
    provider's rate limit is per endpoint, whoever calls. The first client to name an endpoint
    sets its size.
    """
    with _endpoint_lock:
        semaphore = _endpoint_semaphores.get(key)
        if semaphore is None:
            semaphore = _endpoint_semaphores[key] = threading.BoundedSemaphore(limit)
        return semaphore


class ModelCaller:
    """Shared by a ``ModelClient`` and its ``bind`` views: in-flight table, counters, the ledger."""

    def __init__(
        self,
        models: ModelsConfig,
        *,
        repo: LlmCallRepo | None = None,
        api_keys: Mapping[str, ApiKey] | None = None,
        retry: RetryPolicy | None = None,
        seed: int = 0,
        transport: LiteLLMTransport | None = None,
        slot: Slot | None = None,
    ) -> None:
        self.models = models
        self.repo = repo
        self.ledger = Ledger(repo)
        self.slot = slot or no_slot
        self.api_keys = dict(api_keys or {})
        self.retry = retry or RetryPolicy()
        self.redact = Redactor(k.reveal() for k in self.api_keys.values())
        install_log_redaction(self.api_keys.values())
        self.transport = transport or LiteLLMTransport(self.redact)
        self.counters = _Counters()
        self._jitter = Jitter(seed)
        limits: dict[tuple[str, str | None], int] = {}
        for role in ROLES:
            cfg = models.role(role)
            if not cfg.is_offline:
                key = (cfg.model, cfg.api_base)
                # Roles sharing an endpoint share its budget; the strictest setting wins.
                limits[key] = min(limits.get(key, cfg.max_concurrency), cfg.max_concurrency)
        self._semaphores = {key: endpoint_semaphore(key, limit) for key, limit in limits.items()}
        self._inflight: dict[str, list[Any]] = {}
        self._inflight_guard = threading.Lock()

    # plumbing -----------------------------------------------------------------------------------
    def endpoint(self, role: str, cfg: ModelConfig) -> Endpoint:
        key = None
        if cfg.api_key_env:
            key = self.api_keys.get(role)
            if key is None:
                raise ConfigError(
                    f"models.{role}.api_key_env is {cfg.api_key_env}, but no key was passed to the model "
                    "client; entry points resolve keys with resolve_api_keys(settings.models, os.environ)"
                )
        return Endpoint(cfg.model, cfg.api_base, key, cfg.timeout)

    def _semaphore(self, cfg: ModelConfig) -> threading.BoundedSemaphore:
        key = (cfg.model, cfg.api_base)
        found = self._semaphores.get(key)
        # A config passed per call that the constructor did not see still gets the shared bound.
        return found if found is not None else endpoint_semaphore(key, cfg.max_concurrency)

    @contextlib.contextmanager
    def _single_flight(self, key: str) -> Iterator[None]:
        """Identical concurrent requests wait for the first; it fills the cache, they hit it."""
        with self._inflight_guard:
            entry = self._inflight.setdefault(key, [threading.Lock(), 0])
            entry[1] += 1
        try:
            with entry[0]:
                yield
        finally:
            with self._inflight_guard:
                entry[1] -= 1
                if entry[1] == 0:
                    del self._inflight[key]

    def record(self, rec: LlmCallRecord, *, durable: bool = True) -> str | None:
        """Queue the ledger row; its id, or None when this caller keeps no ledger. ``durable``: return
        once it is committed; otherwise it is written with the next batch (``ledger.flush`` forces it)."""
        return self.ledger.add(rec, wait=durable)

    def request_key(self, ctx: CallContext, cfg: ModelConfig, messages: list[Message]) -> str:
        """The cache key of a call: its canonical request (images by hash), prompt and version."""
        return request_hash(
            model=cfg.model,
            api_base=cfg.api_base,
            messages=messages,
            params={"temperature": cfg.temperature, "max_tokens": cfg.max_tokens},
            prompt_id=ctx.prompt_id,
            prompt_version=ctx.prompt_version,
            max_image_side=cfg.max_image_side,
        )

    # the call -----------------------------------------------------------------------------------
    def call(
        self,
        ctx: CallContext,
        cfg: ModelConfig,
        messages: list[Message],
        parse: Callable[[str], Any] | None,
        *,
        use_cache: bool = True,
        reask: Callable[[str], Message] = reask_message,
        durable: bool = True,
    ) -> tuple[Any, CallInfo]:
        """``(parse(reply) or the reply text, info)``; raises ``ModelRequestError`` or ``ModelOutputError``.

        ``durable=False`` returns before the ledger row is committed (batched with others); the
        caller then flushes ``self.ledger`` before it hands results on."""
        endpoint = self.endpoint(ctx.role, cfg)
        key = self.request_key(ctx, cfg, messages)
        self.counters.add("calls")
        with self._single_flight(key):
            if use_cache:
                hit = self.ledger.lookup(key)
                if hit is not None:
                    try:
                        value = parse(hit.response) if parse else hit.response
                    except OutputInvalid as exc:
                        # The schema changed without a version bump: the old reply no longer fits.
                        log.warning(
                            "cached reply %s no longer validates (%s); asking again", hit.call_id, exc
                        )
                    else:
                        self.counters.add("cache_hits")
                        info = CallInfo(
                            role=ctx.role,
                            model=cfg.model,
                            prompt_id=ctx.prompt_id,
                            prompt_version=ctx.prompt_version,
                            request_hash=key,
                            cached=True,
                            tokens_in=0,
                            tokens_out=0,
                            cost=0.0,
                            latency_s=0.0,
                            attempts=0,
                            reasks=0,
                            call_id=hit.call_id,
                            original_cost=hit.cost,
                        )
                        return value, info
            return self._ask(ctx, cfg, endpoint, key, messages, parse, reask, durable)

    def _ask(
        self,
        ctx: CallContext,
        cfg: ModelConfig,
        endpoint: Endpoint,
        key: str,
        messages: list[Message],
        parse: Callable[[str], Any] | None,
        reask: Callable[[str], Message] = reask_message,
        durable: bool = True,
    ) -> tuple[Any, CallInfo]:
        started = time.monotonic()
        tally = _Tally()
        wire = to_wire(messages, cfg.max_image_side)
        asks = cfg.reasks + 1 if parse is not None else 1
        last_text: str | None = None
        problem = ""

        def finish(status: CallStatus, response: str | None, error: str | None) -> CallInfo:
            cost = (
                self.transport.cost(cfg.model, tally.tokens_in, tally.tokens_out) if tally.attempts else 0.0
            )
            latency = time.monotonic() - started
            call_id = self.record(
                LlmCallRecord(
                    request_hash=key,
                    role=ctx.role,
                    model=cfg.model,
                    status=status,
                    run_id=ctx.run_id,
                    shard_id=ctx.shard_id,
                    prompt_id=ctx.prompt_id,
                    prompt_version=ctx.prompt_version,
                    response=response,
                    error=self.redact(error) if error else None,
                    tokens_in=tally.tokens_in,
                    tokens_out=tally.tokens_out,
                    cost=cost,
                    cost_known=cost is not None,
                    latency_s=latency,
                    attempts=tally.attempts,
                    reasks=tally.reasks,
                ),
                durable=durable,
            )
            return CallInfo(
                role=ctx.role,
                model=cfg.model,
                prompt_id=ctx.prompt_id,
                prompt_version=ctx.prompt_version,
                request_hash=key,
                cached=False,
                tokens_in=tally.tokens_in,
                tokens_out=tally.tokens_out,
                cost=cost,
                latency_s=latency,
                attempts=tally.attempts,
                reasks=tally.reasks,
                call_id=call_id,
            )

        for ask in range(asks):
            if ask:
                tally.reasks += 1
                self.counters.add("reasks")
            try:
                reply = self._send(endpoint, cfg, wire, tally)
            except ModelRequestError as exc:
                self.counters.add("failures")
                # The typed kind first (ModelRateLimitError, ModelTimeoutError, …), as item errors say it.
                finish("error", last_text, f"{type(exc).__name__}: {exc}")
                raise
            last_text = reply.text
            if parse is None:
                return reply.text, finish("ok", reply.text, None)
            try:
                value = parse(reply.text)
            except OutputInvalid as exc:
                problem = str(exc)
                if reply.finish_reason == "length":
                    problem += f" (the reply stopped at the {cfg.max_tokens}-token limit; be more concise)"
                log.info(
                    "%s: unusable reply from %s (%s), ask %d of %d",
                    ctx.prompt_id,
                    cfg.model,
                    problem,
                    ask + 1,
                    asks,
                )
                wire = [*wire, {"role": "assistant", "content": reply.text}]
                wire.append(to_wire([reask(problem)], cfg.max_image_side)[0])
                continue
            return value, finish("ok", reply.text, None)
        self.counters.add("failures")
        finish("invalid", last_text, problem)
        raise ModelOutputError(
            f"{ctx.prompt_id or 'completion'} via role {ctx.role} ({cfg.model}): no valid reply after "
            f"{asks} asks; last problem: {problem}"
        )

    def _send(
        self, endpoint: Endpoint, cfg: ModelConfig, wire: list[dict[str, Any]], tally: _Tally
    ) -> RawReply:
        """One exchange, retried on 429, timeouts, connection errors and 5xx with backoff."""
        semaphore = self._semaphore(cfg)
        limit = model_limit_name(cfg.model, cfg.api_base)
        retry = 0
        while True:
            tally.attempts += 1
            self.counters.add("http_requests")
            try:
                # The process bound first, then the cross-process slot: a thread never holds a
                # server slot while it waits for its own process.
                with semaphore, self.slot(limit):
                    reply = self.transport.send(
                        endpoint, wire, temperature=cfg.temperature, max_tokens=cfg.max_tokens
                    )
            except TransportFailure as exc:
                failure = exc.failure
                if not failure.retryable or retry >= cfg.max_retries:
                    raise self._error(failure, tally.attempts) from None
                retry += 1
                self.counters.add("retries")
                delay = self._jitter.delay(self.retry, retry, failure.retry_after)
                log.info(
                    "%s: %s (HTTP %s); retry %d of %d in %.2fs",
                    cfg.model, failure.kind, failure.status, retry, cfg.max_retries, delay,
                )  # fmt: skip
                time.sleep(delay)  # the backoff itself: the one sleep the design allows
                continue
            tally.add(reply)
            return reply

    def _error(self, failure: Failure, attempts: int) -> ModelRequestError:
        cls = _ERRORS[failure.kind]
        what = "rejected the request" if failure.kind == "client" else f"failed after {attempts} attempts"
        return cls(
            self.redact(f"model request {what}: {failure.message}"),
            status_code=failure.status,
            attempts=attempts,
        )
