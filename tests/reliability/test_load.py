"""Load: many model calls through ``ModelClient.map`` against a fake server throwing 429s, and many
simulated devices with latency in one pipeline — everything completes, rows are exact, concurrency
stays bounded, and memory, file descriptors and threads do not grow with the work (a leak shows).

The full sizes (10k calls, sim:16) are ``benchmarks/bench_load.py``; here smaller seeded variants."""

from __future__ import annotations

import pytest

from openmobile_core.llm import ModelClient
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.store import Store
from tests.fakes.llm import FAST_RETRY, fake_models, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer, Faults
from tests.reliability.resources import ResourceWatch

CONCURRENCY = 32
# Generous on purpose: the point is that nothing grows with the number of calls.
MAX_RSS_GROWTH_MB = 500
MAX_FDS = 200
MAX_PIPELINE_RSS_MB = 2000
WARM_UP = 2 * CONCURRENCY


def _calls_under_429s(tmp_path, calls: int) -> None:
    faults = Faults(rate_429=0.10, seed=17)  # Retry-After: 0 plus retry-after-ms: 5
    with FakeOpenAIServer(scores_reply, faults=faults) as server, Store(tmp_path / "data") as store:
        models = fake_models(server.base_url, max_concurrency=CONCURRENCY)
        client = ModelClient(models, store=store, run_id="load", retry=FAST_RETRY)
        inputs = [ScoringInput("Clock", f"Set alarm {i} for 7 AM on weekdays") for i in range(calls)]
        # First use imports litellm and grows its worker threads, the connection pool and the fake
        # server's thread per kept-alive connection to their steady size: not growth.
        client.bind(run_id="warm-up").map(
            TASK_SCORING, [ScoringInput("Clock", f"warm {i}") for i in range(WARM_UP)]
        )
        server.reset_log()
        with ResourceWatch() as watch:
            outcomes = client.map(TASK_SCORING, inputs)
        print(f"{calls} calls at concurrency {CONCURRENCY}: {watch.summary()}")
        assert [o.error for o in outcomes if not o.ok] == []
        assert len(outcomes) == calls
        # In input order: the fake's reason is the instruction's length (1 digit for i < 10, 2 from 10).
        reasons = [o.value.reason for o in outcomes]
        assert reasons[1] == reasons[2] != reasons[10] == reasons[11]
        rate_limited = server.fault_log.count("429")
        assert rate_limited >= calls // 20, "the storm did not happen: the test would prove nothing"
        # Every 429 was retried and nothing else was sent twice: one 200 per call.
        assert len(server.requests) == calls + rate_limited
        assert server.max_in_flight <= CONCURRENCY
        assert store.count("llm_calls", "run_id = 'load' AND status = 'ok'") == calls
        assert store.count("llm_calls") == calls + WARM_UP  # and the warm-up's
        # Each call ended in one successful request; the retries are the 429s plus any connection the
        # busy server dropped (its listen backlog is small), which the client also retried.
        assert client.stats.http_requests - client.stats.retries == calls + WARM_UP
        assert client.stats.retries >= rate_limited
        assert watch.rss_growth_mb < MAX_RSS_GROWTH_MB, watch.summary()
        assert watch.peak_fds - watch.start_fds < MAX_FDS, watch.summary()
        # The map's own threads ended; litellm's and the server's stay at their steady size, give or take
        # a few lazily started ones (it ended at +5 in a long session); a leak grows with the 400 calls.
        assert watch.end_threads <= watch.start_threads + 16, watch.summary()

        # A rerun pays nothing and adds no row.
        server.reset_log()
        again = client.map(TASK_SCORING, inputs)
        assert all(o.ok and o.info.cached for o in again)
        assert server.requests == []
        assert store.count("llm_calls", "run_id = 'load'") == calls


def test_model_calls_under_a_429_storm_all_land_once_with_bounded_resources(tmp_path):
    _calls_under_429s(tmp_path, 400)


@pytest.mark.exhaustive
def test_model_calls_under_a_429_storm_at_2k(tmp_path):
    _calls_under_429s(tmp_path, 2000)


def _pipeline_on_many_devices(tmp_path, devices: int, apps: tuple[str, ...], rollout_limit: int) -> None:
    from tests.reliability.loadrun import pipeline_load

    load = pipeline_load(tmp_path / "data", devices, apps, rollout_limit, latency_scale=0.02)
    print(
        f"pipeline on sim:{devices}: {load.wall_s:.1f} s, leased {sorted(load.leased)}; {load.watch.summary()}"
    )
    assert load.shards and set(load.shards) == {"done"}, load.shards
    # One task per rollout shard and more shards than devices: every device took a lease.
    assert load.leased == {f"sim-{i}" for i in range(devices)}
    assert load.max_leased_at_once <= devices
    assert load.counts["sessions"] == 2 * len(apps)
    assert load.accepted >= len(apps), "too few accepted tasks to load the pool"
    assert load.counts["trajectories"] == load.accepted
    # The first pipeline in a process loads the embedding model (torch + MiniLM, ~700 MiB measured), so
    # a generous bound on growth; bounds relative to the start, since in the whole suite's process the
    # earlier tests' memory and sockets are already there. A leak per device or step still crosses it.
    assert load.watch.rss_growth_mb < MAX_PIPELINE_RSS_MB, load.watch.summary()
    assert load.watch.peak_fds - load.watch.start_fds < MAX_FDS, load.watch.summary()


@pytest.mark.prefect
@pytest.mark.slow
def test_a_pipeline_on_many_latent_devices_leases_every_one_and_completes(prefect_server, tmp_path):
    _pipeline_on_many_devices(tmp_path, 4, ("com.google.android.deskclock",), rollout_limit=6)


@pytest.mark.prefect
@pytest.mark.exhaustive
def test_a_pipeline_on_16_latent_devices(prefect_server, tmp_path):
    from tests.reliability.loadrun import LOAD_APPS

    _pipeline_on_many_devices(tmp_path, 16, LOAD_APPS, rollout_limit=8)
