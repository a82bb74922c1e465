"""The model-call ledger of one caller: rows written in batches (group commit), the not-yet-written replies served as cache hits.

A DuckDB statement costs milliseconds whatever its size, so the writer batches: a finished call queues
its row, and whichever thread finds no write under way becomes the writer and commits everything
queued in one upsert, until the queue is empty (the others waiting find their rows written).
``ModelClient.run`` waits for its row (``wait=True``). ``ModelClient.map`` only queues its items'
rows (the first call to finish once ``BATCH_ROWS`` rows or ``BATCH_AGE_S`` seconds have queued
writes the batch) and flushes before it returns: a process killed mid-map loses the rows of the calls
finished since the last batch, next to the calls in flight that any design loses.
"""

from __future__ import annotations

import logging
import threading
import time

from openmobile_core.store.llm_calls import CachedReply, LlmCallRecord, LlmCallRepo

log = logging.getLogger("openmobile_core.llm")

# A batch nobody waits for is written by the first call to finish once it holds this many rows or its
# oldest row is this old.
BATCH_ROWS = 32
BATCH_AGE_S = 0.1


class Ledger:
    """Thread-safe; ``repo=None`` keeps no ledger (every method is then a no-op)."""

    def __init__(self, repo: LlmCallRepo | None) -> None:
        self.repo = repo
        self._lock = threading.Lock()  # guards every attribute below but ``_writing``
        self._writing = threading.Lock()  # held by the one thread committing a batch
        self._queue: list[LlmCallRecord] = []
        self._queued_at = 0.0  # monotonic time the oldest queued row was queued
        # request hash → an ok reply queued but not committed: an identical request waiting in the
        # single-flight table must find it, or it would pay for the same call again.
        self._pending: dict[str, CachedReply] = {}
        # call id → why its row could not be written (kept until a later write of it succeeds).
        self._failed: dict[str, Exception] = {}
        # request hash → the store's answer when ``warm`` asked (None: no reply), so that a ``map``
        # asks the store once instead of once per item. Dropped when this ledger commits the hash
        # (the answer changed) and by ``forget``. Another ledger's commit is not seen: two clients
        # sending identical requests at the same moment may both pay, as they could before.
        self._known: dict[str, CachedReply | None] = {}
        self._generation = 0  # commits so far (a warm-up that overlapped one is discarded)

    def add(self, rec: LlmCallRecord, *, wait: bool) -> str | None:
        """Queue ``rec``; its row id, or None without a ledger. ``wait``: return once it is committed
        (raising what made the write fail); otherwise write the batch when it is due and nobody else is writing."""
        if self.repo is None:
            return None
        call_id = rec.id
        with self._lock:
            if not self._queue:
                self._queued_at = time.monotonic()
            self._queue.append(rec)
            due = len(self._queue) >= BATCH_ROWS or time.monotonic() - self._queued_at >= BATCH_AGE_S
            if rec.status == "ok" and rec.response is not None:
                self._pending[rec.request_hash] = CachedReply(
                    call_id, rec.response, rec.tokens_in, rec.tokens_out, rec.cost
                )
        if wait:
            self.flush()
            error = self.failure(call_id)
            if error is not None:
                raise error
        elif due and self._writing.acquire(blocking=False):
            try:
                self._drain()
            finally:
                self._writing.release()
        return call_id

    def lookup(self, request_hash: str) -> CachedReply | None:
        """The newest ok reply to this request: a queued one first, then the store's."""
        if self.repo is None:
            return None
        with self._lock:
            hit = self._pending.get(request_hash)
            if hit is not None:
                return hit
            if request_hash in self._known:
                return self._known[request_hash]
        return self.repo.lookup(request_hash)

    def warm(self, request_hashes: list[str]) -> None:
        """Ask the store about many requests at once; ``lookup`` answers them from memory until ``forget``."""
        if self.repo is None or not request_hashes:
            return
        with self._lock:
            generation = self._generation
        hits = self.repo.lookup_many(request_hashes)
        with self._lock:
            if generation != self._generation:
                return  # a commit raced the query: its answer may be stale; lookups ask the store
            for key in request_hashes:
                self._known[key] = hits.get(key)

    def forget(self, request_hashes: list[str]) -> None:
        with self._lock:
            for key in request_hashes:
                self._known.pop(key, None)

    def flush(self) -> None:
        """Return once every row queued before the call is committed (or has failed)."""
        if self.repo is None:
            return
        with self._writing:
            self._drain()

    def failure(self, call_id: str | None) -> Exception | None:
        """What made this call's row fail to be written, if it did."""
        if call_id is None:
            return None
        with self._lock:
            return self._failed.get(call_id)

    def _drain(self) -> None:
        """Commit batches until the queue is empty; the caller holds ``_writing``."""
        assert self.repo is not None
        while True:
            with self._lock:
                batch, self._queue = self._queue, []
            if not batch:
                return
            try:
                self.repo.record_many(batch)
            except Exception as exc:  # kept per row: its caller decides (run raises, map fails the item)
                log.warning("could not write %d llm_calls rows: %s", len(batch), exc)
                self._settle(batch, exc)
            else:
                self._settle(batch, None)

    def _settle(self, batch: list[LlmCallRecord], error: Exception | None) -> None:
        with self._lock:
            self._generation += 1
            for rec in batch:
                self._known.pop(rec.request_hash, None)
                pending = self._pending.get(rec.request_hash)
                if pending is not None and pending.call_id == rec.id:
                    # Committed: the store answers from now on. Failed: not a cache entry at all.
                    del self._pending[rec.request_hash]
                if error is None:
                    self._failed.pop(rec.id, None)
                else:
                    self._failed[rec.id] = error
