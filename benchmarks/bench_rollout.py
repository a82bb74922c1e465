"""Rollout throughput: steps per second of error-intervention episodes on 1 and 4 simulated devices
with the device latency model on (scaled), the 4 vs 1 scaling ratio, and the rollout's overhead per
step above the device's own latency (goal ≤ 10%).

The device's own latency is the time spent inside device calls (the latency model's sleeps plus the
simulator's rendering), measured by a timing wrapper around each device; the overhead is the rest of
the episode's wall time (policies, monitor, planner search, verification, store writes) as a share
of it. Offline backend throughout (planner expert, noisy learner, progress monitor), so no model
latency enters. The throughput runs start with the planner's plan cache cleared; a warm run with the
plans cached gives the loop's own overhead without the planner's search (docs/rollout.md). Run: ``.venv/bin/python benchmarks/bench_rollout.py [--quick] [--latency-scale S]``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_HUB_DISABLE_PROGRESS_BARS", "1")
os.environ.setdefault("TRANSFORMERS_VERBOSITY", "error")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.config import ModelsConfig, RolloutConfig, SimConfig, SynthesisConfig
from openmobile_core.device.sim import LATENCY, SimDevice
from openmobile_core.llm.client import ModelClient
from openmobile_core.rollout.planner import clear_cache
from openmobile_core.rollout.stage import rollout_tasks
from openmobile_core.store import Store
from openmobile_core.store.tasks import TaskRepo
from openmobile_core.synthesis.goals import resolve_goal
from tests.unit.synthesis_helpers import CONTACTS, LABELS, RUN, build_run, synthesize

# The device calls that have a latency (a real device's round trips), and the stability wait made of
# them. Snapshot/restore of the simulator's state (the offline planner's search) is not device time:
# a real device has no such call, so it counts as rollout overhead.
DEVICE_CALLS = (*LATENCY, "wait_until_stable")


class TimedDevice(SimDevice):
    """A simulated phone that adds up the wall time spent inside its own calls."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.device_time = 0.0
        self._depth = 0  # a call made by another call (wait_until_stable → hierarchy) counts once

    def __getattribute__(self, name: str) -> Any:
        value = super().__getattribute__(name)
        if name not in DEVICE_CALLS:
            return value
        return self._timed(value)

    def _timed(self, call: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            self._depth += 1
            start = time.perf_counter()
            try:
                return call(*args, **kwargs)
            finally:
                self._depth -= 1
                if self._depth == 0:
                    self.device_time += time.perf_counter() - start

        return timed


def prepare(data: Path, tasks: int) -> list[str]:
    """Explore Contacts, build its memory and synthesize tasks offline; the first ``tasks`` accepted."""
    build_run(data, apps=(CONTACTS,), sessions=6, steps=10)
    with Store(data) as store:
        client = ModelClient(ModelsConfig(), store=store, run_id=RUN)
        synthesize(store, client, resolve_goal=resolve_goal, config=SynthesisConfig(max_screens_per_app=40))
        accepted = [t.id for t in TaskRepo(store).tasks(RUN, CONTACTS, status="accepted")]
    if len(accepted) < tasks:
        print(f"note: only {len(accepted)} accepted tasks (asked for {tasks})")
    return accepted[:tasks]


def play(
    source: Path, task_ids: list[str], devices: int, scale: float, *, warm: bool = False
) -> tuple[int, float, float]:
    """(steps, wall seconds, device seconds summed over devices) of rolling ``task_ids`` out on
    ``devices`` devices in parallel threads, one slice of the tasks each, on a fresh copy of the run.
    Cold (the default) forgets the planner's cached plans first, so every run pays its searches."""
    if not warm:
        clear_cache()
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "data"
        shutil.copytree(source, data)
        with Store(data) as store:
            client = ModelClient(ModelsConfig(), store=store, run_id=RUN)
            config = RolloutConfig(strategy="error_intervention")
            slices = [task_ids[i::devices] for i in range(devices)]
            phones = [
                TimedDevice(f"sim-{i}", seed=i, config=SimConfig(latency=True, latency_scale=scale))
                for i in range(devices)
            ]
            steps = [0] * devices

            def work(i: int) -> None:
                result = rollout_tasks(
                    store,
                    client.bind(run_id=RUN, shard_id=f"bench:{i}"),
                    phones[i],
                    run_id=RUN,
                    app=CONTACTS,
                    app_label=LABELS[CONTACTS],
                    task_ids=slices[i],
                    config=config,
                    stable_timeout=5.0,
                )
                steps[i] = int(result.as_dict()["steps"])

            threads = [threading.Thread(target=work, args=(i,)) for i in range(devices)]
            start = time.perf_counter()
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            wall = time.perf_counter() - start
            return sum(steps), wall, sum(p.device_time for p in phones)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="fewer tasks")
    parser.add_argument("--latency-scale", type=float, default=0.5, help="scale of the device latency model")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "data"
        task_ids = prepare(data, 8 if args.quick else 16)
        one_steps, one_wall, one_device = play(data, task_ids, 1, args.latency_scale)
        four_steps, four_wall, _ = play(data, task_ids, 4, args.latency_scale)
        # The same episodes again with the plans cached: what the rollout costs besides the search.
        warm_steps, warm_wall, warm_device = play(data, task_ids, 1, args.latency_scale, warm=True)
    one, four = one_steps / one_wall, four_steps / four_wall
    print(
        f"{len(task_ids)} error_intervention episodes, latency scale {args.latency_scale}, planner cache "
        f"cold: 1 device {one_steps} steps in {one_wall:.1f} s = {one:.2f} steps/s; "
        f"4 devices {four_steps} steps in {four_wall:.1f} s = {four:.2f} steps/s"
    )
    print(f"scaling 4 vs 1 devices: {four / one:.2f}x (ideal 4x)")
    for label, steps, wall, device in (
        ("cold (planner searches included)", one_steps, one_wall, one_device),
        ("warm (plans cached)", warm_steps, warm_wall, warm_device),
    ):
        print(
            f"per step on 1 device, {label}: {wall / steps * 1000:.0f} ms, of which the device's own "
            f"{device / steps * 1000:.0f} ms; rollout overhead {(wall - device) / device:.1%} above the "
            "device's latency (goal <= 10%)"
        )


if __name__ == "__main__":
    main()
