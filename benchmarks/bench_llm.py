"""Model-layer throughput: ``ModelClient.map`` against bare litellm threads, at concurrency 16 and 32.

For each concurrency C: 4·C structured calls against a fake server answering after 200 ms, so the
ideal wall time is 4 × 0.2 s = 0.8 s at both. Prints each wall time as a ratio to the ideal, next to
a baseline measured in the same run (bare ``litellm.completion`` on C threads: no cache, no store,
no validation), and the fully cached rerun (0 requests). Each measurement is repeated (``--repeat``,
bare and ours interleaved) and the median reported, since a shared machine's noise is larger than the
difference. The fake server runs in a child process (``ServerProcess``), as a real endpoint is
elsewhere: in-process, its own request handling would compete with the client for the GIL and be
counted as client overhead (``--inproc-server`` measures that way, as the first version of this
benchmark did). Run: ``.venv/bin/python benchmarks/bench_llm.py [--repeat 3] [--concurrency 16 32]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.llm import ModelClient
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.transport import configure_litellm, litellm_module
from openmobile_core.store import Store
from tests.fakes.llm import FAST_RETRY, fake_models, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer, Faults

WAVES, LATENCY = 4, 0.2


class ServerProcess:
    """A ``FakeOpenAIServer`` (``scores_reply``) in a child process: ``base_url``, ``stats()``,
    ``reset_log()`` as the in-process one has (``requests`` is only counted here)."""

    def __init__(self, latency: float = 0.0, rate_429: float = 0.0, retry_after_ms: str | None = "5") -> None:
        args = [sys.executable, __file__, "--serve", str(latency), str(rate_429), retry_after_ms or ""]
        env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
        self._proc = subprocess.Popen(args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
        self.base_url = self._ask("url")

    def _ask(self, command: str) -> str:
        assert self._proc.stdin is not None and self._proc.stdout is not None
        self._proc.stdin.write(command + "\n")
        self._proc.stdin.flush()
        line = self._proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the fake server process exited ({self._proc.poll()})")
        return line.strip()

    def stats(self) -> dict[str, int]:
        """``requests``, ``max_in_flight``, ``faults`` since the last reset."""
        return json.loads(self._ask("stats"))

    def reset_log(self) -> None:
        self._ask("reset")

    def __enter__(self) -> ServerProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        assert self._proc.stdin is not None
        self._proc.stdin.close()
        self._proc.wait(timeout=30)


class _InProcess:
    """The in-process server behind ``ServerProcess``'s interface (``--inproc-server``)."""

    def __init__(self, latency: float) -> None:
        self._server = FakeOpenAIServer(scores_reply, latency=latency).start()
        self.base_url = self._server.base_url

    def stats(self) -> dict[str, int]:
        s = self._server
        return {"requests": len(s.requests), "max_in_flight": s.max_in_flight, "faults": len(s.fault_log)}

    def reset_log(self) -> None:
        self._server.reset_log()

    def __enter__(self) -> _InProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self._server.stop()


def serve(latency: float, rate_429: float, retry_after_ms: str) -> None:
    """The child's side of ``ServerProcess``: one command per stdin line, one answer per stdout line."""
    faults = Faults(rate_429=rate_429, retry_after_ms=retry_after_ms or None, max_errors_per_body=3)
    with FakeOpenAIServer(scores_reply, latency=latency, faults=faults) as server:
        for line in sys.stdin:
            command = line.strip()
            if command == "url":
                answer = server.base_url
            elif command == "stats":
                answer = json.dumps(
                    {
                        "requests": len(server.requests),
                        "max_in_flight": server.max_in_flight,
                        "faults": len(server.fault_log),
                    }
                )
            else:
                server.reset_log()
                answer = "ok"
            print(answer, flush=True)


def bench(concurrency: int, repeat: int, inproc: bool = False) -> dict[str, float]:
    """Median wall times (s) of the bare baseline, ``ModelClient.map`` and its cached rerun."""
    calls = WAVES * concurrency
    litellm = litellm_module()
    times: dict[str, list[float]] = {"bare": [], "ours": [], "cached": []}
    peak = 0
    server_cm = _InProcess(LATENCY) if inproc else ServerProcess(LATENCY)
    with server_cm as server, tempfile.TemporaryDirectory() as tmp:

        def bare(text: str) -> None:
            litellm.completion(
                model="openai/gpt-4o-mini", api_base=server.base_url, api_key="x",
                messages=[{"role": "user", "content": text}], num_retries=0, max_retries=0,
            )  # fmt: skip

        # Warm up connection pools and litellm's lazy imports outside the timed parts.
        with ThreadPoolExecutor(concurrency) as pool:
            list(pool.map(bare, [f"warm {i}" for i in range(concurrency)]))
        with Store(Path(tmp)) as store:
            models = fake_models(server.base_url, max_concurrency=concurrency)
            client = ModelClient(models, store=store, run_id="bench", retry=FAST_RETRY)
            # Same warm-up as the baseline got: first-use costs (pydantic schemas, thread clients).
            client.map(TASK_SCORING, [ScoringInput("Clock", f"warm-up {i}") for i in range(concurrency)])
            for r in range(repeat):
                start = time.perf_counter()
                with ThreadPoolExecutor(concurrency) as pool:
                    list(pool.map(bare, [f"bare {r} {i}" for i in range(calls)]))
                times["bare"].append(time.perf_counter() - start)

                tasks = [
                    ScoringInput("Clock", f"Set alarm {r}.{i} for 7 AM on weekdays") for i in range(calls)
                ]
                server.reset_log()
                start = time.perf_counter()
                outcomes = client.map(TASK_SCORING, tasks)
                times["ours"].append(time.perf_counter() - start)
                assert all(o.ok for o in outcomes), [o.error for o in outcomes if not o.ok][:2]
                stats = server.stats()
                assert stats["requests"] == calls, stats
                peak = max(peak, stats["max_in_flight"])

                server.reset_log()
                start = time.perf_counter()
                client.map(TASK_SCORING, tasks)
                times["cached"].append(time.perf_counter() - start)
                assert not server.stats()["requests"], "the cached rerun must send nothing"
            rows = store.count("llm_calls", "run_id = 'bench'")
    assert peak <= concurrency, f"{peak} requests in flight at concurrency {concurrency}"
    assert rows == concurrency + repeat * calls, rows  # one ledger row per call, cached reruns add none
    return {name: statistics.median(values) for name, values in times.items()} | {"peak": peak}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--concurrency", type=int, nargs="+", default=[16, 32])
    parser.add_argument("--inproc-server", action="store_true", help="the fake server in this process")
    args = parser.parse_args()
    configure_litellm()  # the entry applies litellm's process-wide settings
    ideal = WAVES * LATENCY
    print(f"{WAVES} waves of calls at server latency {LATENCY * 1000:.0f} ms: ideal {ideal:.2f} s; "
          f"median of {args.repeat}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; "
          f"fake server {'in this process' if args.inproc_server else 'in a child process'}")  # fmt: skip
    for concurrency in args.concurrency:
        t = bench(concurrency, args.repeat, args.inproc_server)
        print(f"concurrency {concurrency}, {WAVES * concurrency} calls:")
        print(f"  bare litellm threads : {t['bare']:6.2f} s  ratio to ideal {t['bare'] / ideal:5.2f}")
        print(
            f"  ModelClient.map      : {t['ours']:6.2f} s  ratio to ideal {t['ours'] / ideal:5.2f}"
            f"  (peak in flight {t['peak']:.0f})"
        )
        print(f"  overhead vs bare     : {t['ours'] / t['bare']:5.2f}x")
        print(f"  cached rerun         : {t['cached']:6.2f} s  (0 requests)")
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--serve"]:
        serve(float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] if len(sys.argv) > 4 else "")
    else:
        main()
