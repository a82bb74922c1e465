"""Load: (1) 10k model calls through ``ModelClient.map`` at concurrency 32 against a fake server that
answers 10% of requests with 429; (2) one pipeline (explore → memory → synthesize → rollout)
on 16 simulated devices with the latency model on. Prints wall time, throughput, exact row counts,
peak requests in flight, devices leased, and peak RSS / open fds / threads (bounded: nothing grows
with the work). The tests in tests/reliability/test_load.py are smaller variants of both.

Run: ``.venv/bin/python benchmarks/bench_load.py [--calls 10000] [--devices 16] [--skip-calls|--skip-pipeline]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_llm import ServerProcess
from openmobile_core.llm import ModelClient
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.transport import configure_litellm
from openmobile_core.store import Store
from tests.fakes.llm import FAST_RETRY, fake_models
from tests.reliability.loadrun import LOAD_APPS, pipeline_load
from tests.reliability.resources import ResourceWatch


def model_calls(calls: int, concurrency: int, latency: float) -> None:
    configure_litellm()
    with (
        ServerProcess(latency=latency, rate_429=0.10) as server,
        tempfile.TemporaryDirectory() as tmp,
        Store(Path(tmp)) as store,
    ):
        client = ModelClient(
            fake_models(server.base_url, max_concurrency=concurrency),
            store=store,
            run_id="load",
            retry=FAST_RETRY,
        )
        inputs = [ScoringInput("Clock", f"Set alarm {i} for 7 AM on weekdays") for i in range(calls)]
        with ResourceWatch() as watch:
            start = time.perf_counter()
            outcomes = client.map(TASK_SCORING, inputs)
            wall = time.perf_counter() - start
        stats = server.stats()
        failed = sum(not o.ok for o in outcomes)
        rows = store.count("llm_calls", "run_id = 'load' AND status = 'ok'")
        server.reset_log()
        start = time.perf_counter()
        client.map(TASK_SCORING, inputs)
        rerun = time.perf_counter() - start
        resent = server.stats()["requests"]
    print(
        f"(1) {calls} model calls, concurrency {concurrency}, server latency {latency * 1000:.0f} ms, 10% 429s"
    )
    print(f"    wall {wall:.1f} s = {calls / wall:.0f} calls/s; failed {failed}; ok ledger rows {rows}")
    print(
        f"    requests {stats['requests']} = {calls} + {stats['faults']} answered 429 (all retried); "
        f"peak in flight {stats['max_in_flight']} (bound {concurrency})"
    )
    print(f"    cached rerun {rerun:.1f} s, {resent} requests")
    print(f"    {watch.summary()}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--calls", type=int, default=10_000)
    parser.add_argument("--concurrency", type=int, default=32)
    parser.add_argument("--latency", type=float, default=0.0, help="fake server latency, seconds")
    parser.add_argument("--devices", type=int, default=16)
    parser.add_argument("--latency-scale", type=float, default=0.2, help="of the sim's emulator-like latency")
    parser.add_argument("--skip-calls", action="store_true")
    parser.add_argument("--skip-pipeline", action="store_true")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if not args.skip_calls:
        model_calls(args.calls, args.concurrency, args.latency)
    if not args.skip_pipeline:
        from prefect.testing.utilities import prefect_test_harness

        with prefect_test_harness(server_startup_timeout=120), tempfile.TemporaryDirectory() as tmp:
            load = pipeline_load(Path(tmp), args.devices, LOAD_APPS, 8, args.latency_scale)
        print(
            f"(2) pipeline on sim:{args.devices}, latency ×{args.latency_scale}, {len(LOAD_APPS)} apps: "
            f"wall {load.wall_s:.0f} s"
        )
        print(
            f"    devices leased {len(load.leased)} of {args.devices} (at most {load.max_leased_at_once} at once); "
            f"shards {load.shards}"
        )
        print(f"    rows {load.counts}; trajectories expected {load.accepted}")
        print(f"    {load.watch.summary()}")
    print(f"load average after {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
