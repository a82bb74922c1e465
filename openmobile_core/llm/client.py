"""``ModelClient``: what stages call — a prompt and its input in, the typed output out, model or offline.

    client = ModelClient(settings.models, store=store, api_keys=keys, run_id=run_id)
    functionalities = client.run(FUNCTIONALITY_EXTRACTION, AnnotationInput(...))
    outcomes = client.map(TASK_SCORING, [ScoringInput(...), ...])   # bounded, ordered, never raises

The role's config decides the backend: ``offline`` runs the prompt's offline implementation (and
records a zero-cost row), anything else goes through ``ModelCaller`` and litellm.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from collections.abc import Iterable, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from openmobile_core.config import ModelConfig, ModelsConfig
from openmobile_core.errors import ConfigError, OpenMobileError
from openmobile_core.llm.caller import CallContext, CallInfo, ModelCaller, UsageStats
from openmobile_core.llm.keys import ApiKey
from openmobile_core.llm.messages import Message
from openmobile_core.llm.offline import OfflineBackend, default_offline_backend
from openmobile_core.llm.prompts.base import Prompt
from openmobile_core.llm.retry import RetryPolicy
from openmobile_core.llm.slots import Slot
from openmobile_core.llm.transport import LiteLLMTransport
from openmobile_core.store.db import Store
from openmobile_core.store.llm_calls import LlmCallRecord, LlmCallRepo
from openmobile_core.store.records.producer import Producer

In = TypeVar("In")
Out = TypeVar("Out")
T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class CallResult(Generic[T]):
    value: T
    info: CallInfo


@dataclass(frozen=True, slots=True)
class Outcome(Generic[T]):
    """One item of ``ModelClient.map``: its value, or the typed error that made it fail."""

    value: T | None = None
    error: OpenMobileError | None = None
    info: CallInfo | None = None

    @property
    def ok(self) -> bool:
        return self.error is None

    def unwrap(self) -> T:
        if self.error is not None:
            raise self.error
        return self.value  # type: ignore[return-value]


def _canonical(value: Any) -> Any:
    """Input records as JSON-able data with bytes replaced by their sha256 (for offline call ids)."""
    if isinstance(value, bytes):
        return {"sha256": hashlib.sha256(value).hexdigest()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    return value


def _spare_threads(cfg: ModelConfig) -> int:
    """Threads ``map`` runs beyond the role's in-flight bound (a quarter more, at least 2)."""
    return max(2, cfg.max_concurrency // 4)


def _offline_hash(prompt: Prompt[Any, Any], name: str, inputs: Any) -> str:
    payload = json.dumps([name, prompt.id, prompt.version, _canonical(inputs)], sort_keys=True, default=str)
    return hashlib.sha256(payload.encode()).hexdigest()


class ModelClient:
    """Roles → backends. Thread-safe; ``bind`` makes a view for another run or shard that shares
    the semaphores, the in-flight table and the counters."""

    def __init__(
        self,
        models: ModelsConfig,
        *,
        store: Store | None = None,
        api_keys: Mapping[str, ApiKey] | None = None,
        run_id: str | None = None,
        shard_id: str | None = None,
        retry: RetryPolicy | None = None,
        offline: OfflineBackend | None = None,
        seed: int = 0,
        transport: LiteLLMTransport | None = None,
        slot: Slot | None = None,
        _caller: ModelCaller | None = None,
    ) -> None:
        """``slot`` (limit name → context manager) is held around each real model request, e.g. a
        Prefect global concurrency slot per endpoint (``llm/slots.py``); offline calls take none."""
        self.models = models
        self.run_id = run_id
        self.shard_id = shard_id
        self.offline = offline if offline is not None else default_offline_backend()
        self._caller = _caller or ModelCaller(
            models,
            repo=LlmCallRepo(store) if store is not None else None,
            api_keys=api_keys,
            retry=retry,
            seed=seed,
            transport=transport,
            slot=slot,
        )

    def bind(self, *, run_id: str | None = None, shard_id: str | None = None) -> ModelClient:
        """A view recording under another run/shard, sharing everything else."""
        return ModelClient(
            self.models,
            run_id=run_id if run_id is not None else self.run_id,
            shard_id=shard_id,
            offline=self.offline,
            _caller=self._caller,
        )

    @property
    def stats(self) -> UsageStats:
        return self._caller.counters.snapshot()

    def config(self, role: str) -> ModelConfig:
        return self.models.role(role)

    def is_offline(self, role: str) -> bool:
        return self.config(role).is_offline

    def producer(self, prompt: Prompt[Any, Any], role: str | None = None) -> Producer:
        """Who answers ``prompt`` with the configuration as it is now (no call yet: no call id).
        Stages compare it with the producer stored on earlier output to decide whether to redo it."""
        role = role or prompt.role
        cfg = self.config(role)
        if cfg.is_offline:
            impl = self.offline.get(prompt.id)
            name = impl.name if impl is not None else "offline"
            return Producer("offline", name, prompt.id, prompt.version)
        return Producer("model", cfg.model, prompt.id, prompt.version)

    def describe(self, role: str) -> str:
        """The model a role uses, for logs and tables (never a key)."""
        cfg = self.config(role)
        return cfg.model + (f" @ {cfg.api_base}" if cfg.api_base else "")

    # structured calls ---------------------------------------------------------------------------
    def run(
        self, prompt: Prompt[In, Out], inputs: In, *, role: str | None = None, use_cache: bool = True
    ) -> Out:
        """The prompt's output record for ``inputs``.

        Raises ``ModelRequestError`` (``transient`` tells whether a later retry may work),
        ``ModelOutputError`` (no reply validated; the call is recorded as failed) or ``ConfigError``.
        """
        return self.run_detailed(prompt, inputs, role=role, use_cache=use_cache).value

    def run_detailed(
        self, prompt: Prompt[In, Out], inputs: In, *, role: str | None = None, use_cache: bool = True
    ) -> CallResult[Out]:
        return self._run(prompt, inputs, role=role, use_cache=use_cache, durable=True)

    def _run(
        self,
        prompt: Prompt[In, Out],
        inputs: In,
        *,
        role: str | None,
        use_cache: bool,
        durable: bool,
        messages: list[Message] | None = None,
    ) -> CallResult[Out]:
        """``run_detailed``; ``durable=False`` returns before the ledger row is committed (``map``
        flushes the ledger before it returns); ``messages``: ``prompt.format_input(inputs)`` if known."""
        role = role or prompt.role
        cfg = self.config(role)
        ctx = CallContext(role, prompt.id, prompt.version, self.run_id, self.shard_id)
        if cfg.is_offline:
            return self._run_offline(prompt, inputs, ctx, durable)
        if messages is None:
            messages = prompt.format_input(inputs)
        value, info = self._caller.call(
            ctx,
            cfg,
            messages,
            lambda text: prompt.parse(text, inputs),
            use_cache=use_cache,
            reask=prompt.reask,
            durable=durable,
        )
        return CallResult(value, info)

    def map(
        self,
        prompt: Prompt[In, Out],
        inputs: Iterable[In],
        *,
        role: str | None = None,
        max_workers: int | None = None,
        use_cache: bool = True,
    ) -> list[Outcome[Out]]:
        """``run`` over many inputs on a thread pool; results in input order, failures as ``Outcome.error``.

        Every item's ledger row is committed before this returns (rows are written in batches while
        it runs, ``llm/ledger.py``); an item whose row could not be written fails with that error.
        Only ``OpenMobileError``s are caught: anything else is a bug and propagates.
        """
        items = list(inputs)
        role = role or prompt.role
        cfg = self.config(role)
        ledger = self._caller.ledger
        formatted: list[list[Message] | None] = [None] * len(items)
        keys: list[str] = []
        if not cfg.is_offline and len(items) > 1:
            # Format every request up front so the cache is asked once for all of them, not once
            # per item on the worker threads (each query costs milliseconds).
            ctx = CallContext(role, prompt.id, prompt.version, self.run_id, self.shard_id)
            for i, item in enumerate(items):
                try:
                    formatted[i] = messages = prompt.format_input(item)
                except OpenMobileError:
                    continue  # formatted again on its thread, where the error becomes its Outcome
                keys.append(self._caller.request_key(ctx, cfg, messages))
            if use_cache:
                ledger.warm(keys)

        def one(index: int) -> Outcome[Out]:
            try:
                result = self._run(
                    prompt,
                    items[index],
                    role=role,
                    use_cache=use_cache,
                    # The row is queued and committed with its neighbours' (or at the flush below):
                    # waiting for it here measured 1.6x slower at concurrency 16 and 32. A process
                    # killed meanwhile loses the queued rows, as it loses the calls in flight.
                    durable=False,
                    messages=formatted[index],
                )
            except OpenMobileError as exc:
                return Outcome(error=exc)
            return Outcome(value=result.value, info=result.info)

        try:
            if cfg.is_offline or len(items) <= 1:
                outcomes = [one(i) for i in range(len(items))]
            else:
                # More threads than the endpoint's in-flight bound (the semaphore in ModelCaller
                # holds that bound): while max_concurrency requests are out, the spare threads
                # hash, parse and queue ledger rows, so the next request leaves as soon as a slot
                # frees instead of after its thread's bookkeeping.
                workers = min(max_workers or cfg.max_concurrency + _spare_threads(cfg), len(items))
                with ThreadPoolExecutor(max_workers=workers, thread_name_prefix=f"llm-{role}") as pool:
                    outcomes = list(pool.map(one, range(len(items))))
        finally:
            ledger.flush()
            ledger.forget(keys)
        return [self._settled(o) for o in outcomes]

    def _settled(self, outcome: Outcome[Out]) -> Outcome[Out]:
        """``outcome``, failed when its ledger row was not written (a value nobody paid for on record
        must not be used: a rerun could not find it and the ledger would under-count)."""
        error = self._caller.ledger.failure(outcome.info.call_id if outcome.info is not None else None)
        if error is None or not outcome.ok:
            return outcome
        if not isinstance(error, OpenMobileError):
            raise error
        return Outcome(error=error, info=outcome.info)

    # free text ----------------------------------------------------------------------------------
    def complete(
        self,
        role: str,
        messages: list[Message],
        *,
        prompt_id: str | None = None,
        prompt_version: str | None = None,
        use_cache: bool = True,
    ) -> CallResult[str]:
        """The raw reply text to ``messages`` (cached and accounted like any call; no offline form)."""
        cfg = self.config(role)
        if cfg.is_offline:
            raise ConfigError(
                f"role {role} is offline; free-text completion needs a model (set models.{role}.model)"
            )
        ctx = CallContext(role, prompt_id, prompt_version, self.run_id, self.shard_id)
        text, info = self._caller.call(ctx, cfg, messages, None, use_cache=use_cache)
        return CallResult(text, info)

    # offline ------------------------------------------------------------------------------------
    def _run_offline(
        self, prompt: Prompt[In, Out], inputs: In, ctx: CallContext, durable: bool = True
    ) -> CallResult[Out]:
        impl = self.offline.get(prompt.id)
        if impl is None:
            raise ConfigError(
                f"role {ctx.role} is offline, but prompt {prompt.id!r} has no offline implementation yet "
                f"(available: {', '.join(self.offline.prompt_ids())}); set models.{ctx.role}.model"
            )
        key = _offline_hash(prompt, impl.name, inputs)
        started = time.monotonic()
        self._caller.counters.add("calls")
        self._caller.counters.add("offline_calls")
        record = dict(
            request_hash=key,
            role=ctx.role,
            model=impl.name,
            run_id=ctx.run_id,
            shard_id=ctx.shard_id,
            prompt_id=prompt.id,
            prompt_version=prompt.version,
            tokens_in=0,
            tokens_out=0,
            cost=0.0,
            cost_known=True,
            attempts=0,
        )
        try:
            value = impl.run(inputs)
        except OpenMobileError as exc:
            self._caller.counters.add("failures")
            self._caller.record(
                LlmCallRecord(status="error", error=str(exc), latency_s=time.monotonic() - started, **record),
                durable=durable,
            )
            raise
        latency = time.monotonic() - started
        response = json.dumps(_canonical(value), ensure_ascii=False, default=str)
        call_id = self._caller.record(
            LlmCallRecord(status="ok", response=response, latency_s=latency, **record), durable=durable
        )
        info = CallInfo(
            role=ctx.role,
            model=impl.name,
            prompt_id=prompt.id,
            prompt_version=prompt.version,
            request_hash=key,
            cached=False,
            tokens_in=0,
            tokens_out=0,
            cost=0.0,
            latency_s=latency,
            attempts=0,
            reasks=0,
            offline=True,
            call_id=call_id,
        )
        return CallResult(value, info)
