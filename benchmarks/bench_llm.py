"""Model-layer throughput: ``ModelClient.map`` against bare litellm threads, at concurrency 16 and 32.

For each concurrency C: 4·C structured calls against a fake server answering after 200 ms, so the
ideal wall time is 4 × 0.2 s = 0.8 s at both. Prints each wall time as a ratio to the ideal, next to
a baseline measured in the same run (bare ``litellm.completion`` on C threads: no cache, no store,
no validation), and the fully cached rerun (0 requests). Each measurement is repeated (``--repeat``,
bare and ours interleaved) and the median reported, since a shared machine's noise is larger than the
difference. Run: ``.venv/bin/python benchmarks/bench_llm.py [--repeat 3] [--concurrency 16 32]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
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
from tests.fakes.openai_server import FakeOpenAIServer

WAVES, LATENCY = 4, 0.2


def bench(concurrency: int, repeat: int) -> dict[str, float]:
    """Median wall times (s) of the bare baseline, ``ModelClient.map`` and its cached rerun."""
    calls = WAVES * concurrency
    litellm = litellm_module()
    times: dict[str, list[float]] = {"bare": [], "ours": [], "cached": []}
    peak = 0
    with FakeOpenAIServer(scores_reply, latency=LATENCY) as server, tempfile.TemporaryDirectory() as tmp:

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
                assert len(server.requests) == calls
                peak = max(peak, server.max_in_flight)

                server.reset_log()
                start = time.perf_counter()
                client.map(TASK_SCORING, tasks)
                times["cached"].append(time.perf_counter() - start)
                assert not server.requests, "the cached rerun must send nothing"
            rows = store.count("llm_calls", "run_id = 'bench'")
    assert peak <= concurrency, f"{peak} requests in flight at concurrency {concurrency}"
    assert rows == concurrency + repeat * calls, rows  # one ledger row per call, cached reruns add none
    return {name: statistics.median(values) for name, values in times.items()} | {"peak": peak}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--concurrency", type=int, nargs="+", default=[16, 32])
    args = parser.parse_args()
    configure_litellm()  # the entry applies litellm's process-wide settings
    ideal = WAVES * LATENCY
    print(f"{WAVES} waves of calls at server latency {LATENCY * 1000:.0f} ms: ideal {ideal:.2f} s; "
          f"median of {args.repeat}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")  # fmt: skip
    for concurrency in args.concurrency:
        t = bench(concurrency, args.repeat)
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
    main()
