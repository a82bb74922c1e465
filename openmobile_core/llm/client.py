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
        role = role or prompt.role
        cfg = self.config(role)
        ctx = CallContext(role, prompt.id, prompt.version, self.run_id, self.shard_id)
        if cfg.is_offline:
            return self._run_offline(prompt, inputs, ctx)
        messages = prompt.format_input(inputs)
        value, info = self._caller.call(
            ctx,
            cfg,
            messages,
            lambda text: prompt.parse(text, inputs),
            use_cache=use_cache,
            reask=prompt.reask,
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

        Only ``OpenMobileError``s are caught: anything else is a bug and propagates.
        """
        items = list(inputs)
        role = role or prompt.role
        cfg = self.config(role)

        def one(item: In) -> Outcome[Out]:
            try:
                result = self.run_detailed(prompt, item, role=role, use_cache=use_cache)
            except OpenMobileError as exc:
                return Outcome(error=exc)
            return Outcome(value=result.value, info=result.info)

        if cfg.is_offline or len(items) <= 1:
            return [one(item) for item in items]
        workers = min(max_workers or cfg.max_concurrency, len(items))
        with ThreadPoolExecutor(max_workers=workers, thread_name_prefix=f"llm-{role}") as pool:
            return list(pool.map(one, items))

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
    def _run_offline(self, prompt: Prompt[In, Out], inputs: In, ctx: CallContext) -> CallResult[Out]:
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
                LlmCallRecord(status="error", error=str(exc), latency_s=time.monotonic() - started, **record)
            )
            raise
        latency = time.monotonic() - started
        response = json.dumps(_canonical(value), ensure_ascii=False, default=str)
        call_id = self._caller.record(
            LlmCallRecord(status="ok", response=response, latency_s=latency, **record)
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
