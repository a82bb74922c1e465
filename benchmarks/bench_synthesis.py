"""Synthesis throughput: tasks per second through generation + judge + filter against a 200 ms fake
model server at concurrency 16, as a ratio to the ideal (model calls × latency / concurrency), and
tokens per accepted task (prompt + completion, generator and judge).

The fake server reports usage as a provider would estimate it (text length / 4, plus 765 tokens an
image), so the token figure is an estimate of a real model's bill, not a measurement. Run:
``.venv/bin/python benchmarks/bench_synthesis.py``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.config import SynthesisConfig
from openmobile_core.llm.transport import configure_litellm
from openmobile_core.store import Store
from tests.fakes.openai_server import FakeOpenAIServer, RecordedRequest, Reply
from tests.unit.synthesis_helpers import CONTACTS, RUN, build_run, model_client, synthesize, tasks_reply

CONCURRENCY, LATENCY = 16, 0.2
SCORES = '{"complexity": 4, "clarity": 5, "reasonableness": 5, "reason": "concrete and feasible"}'


def reply(request: RecordedRequest) -> Reply:
    content = SCORES if "Instruction:" in request.text() else tasks_reply(request)
    prompt_tokens = len(request.text()) // 4 + 765 * len(request.images())
    return Reply(content=content, prompt_tokens=prompt_tokens, completion_tokens=len(content) // 4)


def main() -> None:
    configure_litellm()
    with tempfile.TemporaryDirectory() as tmp, FakeOpenAIServer(reply, latency=LATENCY) as server:
        data = Path(tmp) / "data"
        build_run(data, apps=(CONTACTS,), sessions=6, steps=12)
        with Store(data) as store:
            client = model_client(
                store, server.base_url, roles=("generator", "judge"), max_concurrency=CONCURRENCY
            )
            server.reset_log()
            start = time.perf_counter()
            result = synthesize(store, client, config=SynthesisConfig(max_screens_per_app=64))
            wall = time.perf_counter() - start
            calls = len(server.requests)
            rows = (
                store.cursor()
                .execute(
                    "SELECT role, sum(tokens_in), sum(tokens_out) FROM llm_calls WHERE run_id = ? "
                    "AND role IN ('generator', 'judge') GROUP BY role ORDER BY role",
                    [RUN],
                )
                .fetchall()
            )
            server.reset_log()
            start = time.perf_counter()
            synthesize(store, client, config=SynthesisConfig(max_screens_per_app=64))
            rerun = time.perf_counter() - start
    ideal = calls * LATENCY / CONCURRENCY
    tokens = sum(int(i or 0) + int(o or 0) for _, i, o in rows)
    print(
        f"sources {result.sources}, tasks {result.generated}, accepted {result.accepted}, model calls {calls}"
    )
    print(
        f"wall {wall:.2f} s; ideal {ideal:.2f} s ({calls} calls × {LATENCY} s / {CONCURRENCY}); ratio {wall / ideal:.2f}"
    )
    print(f"tasks/s {result.generated / wall:.1f} (ideal {result.generated / ideal:.1f})")
    for role, i, o in rows:
        print(f"  {role}: {int(i or 0)} prompt + {int(o or 0)} completion tokens (estimated by the fake)")
    if result.accepted:
        print(f"tokens per accepted task: {tokens / result.accepted:.0f}")
    print(f"second run (no model call): {rerun:.2f} s")


if __name__ == "__main__":
    main()
