"""A real Prefect server (``prefect server start``) on 127.0.0.1 and real process workers, as
subprocesses, for the tests of deployments, schedules, the UI's retry and several hosts.

Not a fake: the same server and worker a user starts (docs/operations.md), on a free loopback port
with its own PREFECT_HOME and SQLite database under the test's temporary directory.
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import httpx
from prefect.client.base import PrefectHttpxSyncClient

BIN = Path(sys.executable).parent


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def base_env(home: Path) -> dict[str, str]:
    """The environment of every process the tests start: offline, quiet, no telemetry, its own home."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PREFECT_", "OPENMOBILE_"))}
    env.update(
        {
            "PREFECT_HOME": str(home),
            "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
            "DO_NOT_TRACK": "1",
            "HF_HUB_OFFLINE": "1",
            "TRANSFORMERS_OFFLINE": "1",
            "LITELLM_LOCAL_MODEL_COST_MAP": "True",
            "PYTHONUNBUFFERED": "1",
        }
    )
    return env


# A scheduler that looks every second and schedules the next runs at once (the defaults: every 60 s).
SCHEDULER_SETTINGS = {
    # A recently changed deployment gets its scheduled runs within ~2 s (default 5 s). Faster loops
    # (every service each second) keep SQLite busy enough that the API answers 503 under load.
    "PREFECT_SERVER_SERVICES_SCHEDULER_RECENT_DEPLOYMENTS_LOOP_SECONDS": "2",
}


@dataclass(frozen=True)
class PrefectServer:
    api_url: str  # http://127.0.0.1:PORT/api
    home: Path
    log: Path

    def env(self, **extra: str) -> dict[str, str]:
        """The environment of a client of this server (a worker, the CLI, a flow run)."""
        env = base_env(self.home)
        env["PREFECT_API_URL"] = self.api_url
        env.update(extra)
        return env

    def client(self) -> httpx.Client:
        # Prefect's own client class: it retries 429/502/503 with back-off as every Prefect client
        # does; a busy SQLite server answers 503 and a bare httpx.Client would fail the test on it.
        return PrefectHttpxSyncClient(base_url=self.api_url, timeout=30)


@contextlib.contextmanager
def running_server(
    home: Path, timeout: float = 180.0, env: Mapping[str, str] | None = None
) -> Iterator[PrefectServer]:
    """Start ``prefect server start`` bound to 127.0.0.1 on a free port; stop it on exit. ``env`` adds
    server settings (e.g. ``SCHEDULER_SETTINGS`` for the tests of schedules)."""
    home.mkdir(parents=True, exist_ok=True)
    port = free_port()
    api = f"http://127.0.0.1:{port}/api"
    server_env = base_env(home)  # its own name: reusing `env` dropped the caller's settings
    server_env.update(
        {
            "PREFECT_API_DATABASE_CONNECTION_URL": f"sqlite+aiosqlite:///{home / 'prefect.db'}",
            "PREFECT_UI_API_URL": api,
            "PREFECT_SERVER_API_HOST": "127.0.0.1",
            "PREFECT_SERVER_API_PORT": str(port),
            **dict(env or {}),
        }
    )
    log = home / "server.log"
    with log.open("wb") as out:
        proc = subprocess.Popen(
            [str(BIN / "prefect"), "server", "start", "--host", "127.0.0.1", "--port", str(port)],
            env=server_env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    try:
        wait_healthy(api, proc, log, timeout)
        yield PrefectServer(api, home, log)
    finally:
        stop(proc)


def wait_healthy(api: str, proc: subprocess.Popen, log: Path, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"prefect server exited with {proc.returncode}:\n{log.read_text()[-3000:]}")
        with contextlib.suppress(httpx.HTTPError):
            if httpx.get(f"{api}/health", timeout=2).status_code == 200:
                return
        time.sleep(0.5)
    raise RuntimeError(f"prefect server not healthy after {timeout:.0f}s:\n{log.read_text()[-3000:]}")


def stop(proc: subprocess.Popen, grace: float = 20.0) -> None:
    """Stop a process group started with ``start_new_session`` (a worker's flow runs too)."""
    if proc.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, 15)
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, 9)
        proc.wait(5)


@contextlib.contextmanager
def running_worker(
    server: PrefectServer,
    pool: str,
    cwd: Path,
    name: str,
    *,
    limit: int = 1,
    env: Mapping[str, str] | None = None,
    command: list[str] | None = None,
) -> Iterator[Path]:
    """A ``prefect worker start --type process`` on ``pool`` in ``cwd`` (the host's working
    directory), polling every second; yields its log file. ``command`` starts the worker another way
    (e.g. ``openmobile worker``, which becomes that command)."""
    cwd.mkdir(parents=True, exist_ok=True)
    log = cwd / f"worker-{name}.log"
    worker_env = server.env(
        PREFECT_WORKER_QUERY_SECONDS="1",
        PREFECT_WORKER_PREFETCH_SECONDS="1",
        PREFECT_RUNNER_POLL_FREQUENCY="1",
        **dict(env or {}),
    )
    with log.open("wb") as out:
        proc = subprocess.Popen(
            command or [
                str(BIN / "prefect"), "worker", "start", "--pool", pool, "--type", "process",
                "--name", name, "--limit", str(limit),
            ],
            cwd=cwd,
            env=worker_env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )  # fmt: skip
    try:
        yield log
    finally:
        stop(proc)


def wait_for(predicate, timeout: float, what: str, every: float = 1.0):
    """Poll ``predicate`` until it returns something truthy; fail naming ``what`` after ``timeout``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"timed out after {timeout:.0f}s waiting for {what}")


def _drain_prefect_workers() -> None:
    """Flush and forget the process's event and log senders: each binds to the API URL current when it
    was created, so one made under another server would send this process's later runs there."""
    from prefect.events.worker import EventsWorker
    from prefect.logging.handlers import APILogWorker

    EventsWorker.drain_all(timeout=20)
    APILogWorker.drain_all(timeout=20)


@contextlib.contextmanager
def api_of(server: PrefectServer) -> Iterator[None]:
    """Talk to ``server`` from this (pytest) process — flows run in-process, clients — and afterwards
    leave the session's own temporary server (``prefect_test_harness``) working as before."""
    from prefect.settings import PREFECT_API_URL, temporary_settings

    _drain_prefect_workers()
    try:
        with temporary_settings({PREFECT_API_URL: server.api_url}):
            yield
    finally:
        _drain_prefect_workers()
