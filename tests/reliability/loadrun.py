"""One pipeline run on many simulated devices with latency, instrumented: devices leased (and how many
at once), row counts, shard statuses, resources — shared by tests/reliability/test_load.py and
benchmarks/bench_load.py."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from openmobile_core.device.pool import DevicePool
from tests.reliability.resources import ResourceWatch

LOAD_APPS = ("com.google.android.deskclock", "org.tasks", "com.arduia.expense", "com.google.android.contacts")


@dataclass
class PipelineLoad:
    """What one load pipeline did (for the benchmark's print and the test's asserts)."""

    wall_s: float
    leased: set[str]
    max_leased_at_once: int
    counts: dict[str, int]
    accepted: int
    shards: dict[str, int]  # status → shards
    watch: ResourceWatch


def pipeline_load(
    data_dir: Path, devices: int, apps: tuple[str, ...], rollout_limit: int, latency_scale: float
) -> PipelineLoad:
    """One pipeline run on ``sim:<devices>`` with latency; needs a Prefect API (a test harness or server)."""
    from flows.pipeline import PipelineParams, StageBudgets, StageSwitches, pipeline_flow
    from openmobile_core.config import Settings
    from openmobile_core.store.runs import RunRepo
    from openmobile_core.store.tasks import TaskRepo
    from tasks.runtime import close_all, store_for

    settings = Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "devices": {"spec": f"sim:{devices}", "sim": {"latency": True, "latency_scale": latency_scale}},
            "explore": {"steps": 4},
            # One task per rollout shard, so the shards outnumber the devices and every one is leased.
            "rollout": {
                "tasks_per_shard": 1,
                "max_steps": 8,
                "planner_budget": 300,
                "rewrite_reasoning": False,
            },
            "orchestration": {"retries": 1, "retry_delay": 0.0},
        }
    )
    leased: set[str] = set()
    at_once = [0, 0]  # now, max
    lock = threading.Lock()
    acquire, release = DevicePool.acquire, DevicePool.release

    # Counting wrappers around the real lease methods (the pool itself runs unchanged).
    def counting_acquire(pool: DevicePool, timeout: float | None = None) -> Any:
        device = acquire(pool, timeout)
        with lock:
            leased.add(device.serial)
            at_once[0] += 1
            at_once[1] = max(at_once)
        return device

    def counting_release(pool: DevicePool, device: Any, error: BaseException | None = None) -> None:
        with lock:
            at_once[0] -= 1
        release(pool, device, error)

    params = PipelineParams(
        run="load",
        apps=list(apps),
        budgets=StageBudgets(sessions_per_app=2, rollout_limit=rollout_limit),
        stages=StageSwitches(export=False, analyze=False),  # explore → memory → synthesize → rollout
    )
    DevicePool.acquire, DevicePool.release = counting_acquire, counting_release  # type: ignore[method-assign]
    try:
        with ResourceWatch() as watch:
            start = time.perf_counter()
            pipeline_flow(params=params, config=settings.model_dump(mode="json"))
            wall = time.perf_counter() - start
        store = store_for(data_dir)
        counts = {t: n for t, n in store.table_counts("load").items() if n}
        shards: dict[str, int] = {}
        for shard in RunRepo(store).shards(run_id="load"):
            shards[shard.status] = shards.get(shard.status, 0) + 1
        accepted = sum(
            min(
                rollout_limit,
                len([t for t in TaskRepo(store).tasks("load", app=a) if t.status == "accepted"]),
            )
            for a in apps
        )
    finally:
        DevicePool.acquire, DevicePool.release = acquire, release  # type: ignore[method-assign]
        close_all()
    return PipelineLoad(wall, leased, at_once[1], counts, accepted, shards, watch)
