"""Model-layer throughput: 64 structured calls at concurrency 16 against a 200 ms fake server.

Prints wall time as a ratio to the ideal 64/16 × 0.2 s, next to a baseline measured in the same
run (bare ``litellm.completion`` on 16 threads, no cache, no store, no validation), and the time
of the fully cached rerun. Run: ``.venv/bin/python benchmarks/bench_llm.py``.
"""

from __future__ import annotations

import os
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

CALLS, CONCURRENCY, LATENCY = 64, 16, 0.2


def main() -> None:
    ideal = CALLS / CONCURRENCY * LATENCY
    configure_litellm()  # the entry applies litellm's process-wide settings
    litellm = litellm_module()
    with FakeOpenAIServer(scores_reply, latency=LATENCY) as server, tempfile.TemporaryDirectory() as tmp:
        # Warm up connection pools and litellm's lazy imports outside the timed parts.
        litellm.completion(
            model="openai/gpt-4o-mini", api_base=server.base_url, api_key="x",
            messages=[{"role": "user", "content": "warm"}], num_retries=0, max_retries=0,
        )  # fmt: skip

        def bare(i: int) -> None:
            litellm.completion(
                model="openai/gpt-4o-mini", api_base=server.base_url, api_key="x",
                messages=[{"role": "user", "content": f"bare {i}"}], num_retries=0, max_retries=0,
            )  # fmt: skip

        start = time.perf_counter()
        with ThreadPoolExecutor(CONCURRENCY) as pool:
            list(pool.map(bare, range(CALLS)))
        baseline = time.perf_counter() - start

        tasks = [ScoringInput("Clock", f"Set alarm {i} for 7 AM on weekdays") for i in range(CALLS)]
        with Store(Path(tmp)) as store:
            models = fake_models(server.base_url, max_concurrency=CONCURRENCY)
            client = ModelClient(models, store=store, run_id="bench", retry=FAST_RETRY)
            # Same warm-up as the baseline got: first-use costs (pydantic schemas, thread clients).
            client.map(TASK_SCORING, [ScoringInput("Clock", f"warm-up {i}") for i in range(CONCURRENCY)])
            server.reset_log()
            start = time.perf_counter()
            outcomes = client.map(TASK_SCORING, tasks)
            ours = time.perf_counter() - start
            assert all(o.ok for o in outcomes), [o.error for o in outcomes if not o.ok][:2]
            peak = server.max_in_flight
            start = time.perf_counter()
            client.map(TASK_SCORING, tasks)
            cached = time.perf_counter() - start
            assert len(server.requests) == CALLS, "the cached rerun must send nothing"

    print(
        f"{CALLS} calls, concurrency {CONCURRENCY}, server latency {LATENCY * 1000:.0f} ms; ideal {ideal:.2f} s"
    )
    print(f"  bare litellm threads : {baseline:6.2f} s  ratio to ideal {baseline / ideal:5.2f}")
    print(
        f"  ModelClient.map      : {ours:6.2f} s  ratio to ideal {ours / ideal:5.2f}  (peak in flight {peak})"
    )
    print(f"  overhead vs bare     : {ours / baseline:5.2f}x")
    print(f"  cached rerun         : {cached:6.2f} s  (0 requests)")


if __name__ == "__main__":
    main()
