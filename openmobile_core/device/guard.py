"""``CallGuard``: run a call on a worker thread and stop waiting for it after a deadline.

``U2Device`` puts every uiautomator2/adbutils call under one, so that no client path (retries,
restarts of the uiautomator server, sockets with long timeouts) can hang the caller.
"""

from __future__ import annotations

import itertools
import queue
import threading
from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T")


class CallGuard:
    """Runs calls on a worker thread and stops waiting after a deadline (the stuck call is abandoned).

    The worker exits after ``idle`` seconds without work (the next call starts another), so an
    unclosed device leaves no thread behind for long.
    """

    _count = itertools.count()

    def __init__(self, name: str, idle: float = 30.0) -> None:
        self.name = f"{name}#{next(self._count)}"
        self._idle = idle
        self._lock = threading.Lock()
        self._jobs: queue.Queue[Any] | None = None

    def _submit(self, job: Callable[[], None]) -> queue.Queue[Any]:
        with self._lock:  # submit under the lock: an idle worker cannot retire past a new job
            if self._jobs is None:
                self._jobs = queue.Queue()
                threading.Thread(target=self._work, args=(self._jobs,), name=self.name, daemon=True).start()
            self._jobs.put(job)
            return self._jobs

    def _work(self, jobs: queue.Queue[Any]) -> None:
        while True:
            try:
                job = jobs.get(timeout=self._idle)
            except queue.Empty:
                with self._lock:
                    if not jobs.empty():
                        continue
                    if self._jobs is jobs:
                        self._jobs = None
                return
            if job is None:
                return
            job()

    def run(self, fn: Callable[[], T], timeout: float) -> T:
        done = threading.Event()
        box: dict[str, Any] = {}

        def job() -> None:
            try:
                box["value"] = fn()
            except BaseException as exc:
                box["error"] = exc
            finally:
                done.set()

        jobs = self._submit(job)
        if not done.wait(timeout):
            with self._lock:  # abandon the stuck worker; it exits once its call returns
                if self._jobs is jobs:
                    self._jobs = None
            jobs.put(None)
            raise TimeoutError(f"no answer within {timeout:.1f}s")
        if "error" in box:
            raise box["error"]
        return box["value"]

    def close(self) -> None:
        with self._lock:
            if self._jobs is not None:
                self._jobs.put(None)
                self._jobs = None
