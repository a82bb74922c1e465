"""Exploration benchmarks: steps/s per simulated device with latency, 1→4 device scaling, and
random walk vs frontier coverage of ground-truth screen templates at the same step budget, each
with its share of no-op steps (next screen equal to the screen).

Run: .venv/bin/python benchmarks/bench_explore.py [--quick]
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path

from openmobile_core.config import ExploreConfig, SimConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.explore.shard import explore_app
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.llm.offline.text_input import HintTextInput
from openmobile_core.sim.apps import user_packages
from openmobile_core.sim.catalog import template_of
from openmobile_core.store import Store
from openmobile_core.store.exploration import ExplorationRepo

TEXT = RoleTextSource(lambda req: HintTextInput().run(req).text)


def throughput(devices: int, sessions: int, steps: int, latency_scale: float) -> float:
    """Steps per second with ``devices`` devices exploring different apps in parallel threads."""
    apps = user_packages()
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp)) as store:
        cfg = ExploreConfig(steps=steps)

        def work(i: int) -> None:
            dev = SimDevice(f"sim-{i}", seed=i, config=SimConfig(latency=True, latency_scale=latency_scale))
            explore_app(
                store,
                dev,
                run_id="bench",
                app=apps[i % len(apps)],
                session_indices=range(sessions),
                run_seed=1,
                cfg=cfg,
                text=TEXT,
            )

        threads = [threading.Thread(target=work, args=(i,)) for i in range(devices)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        elapsed = time.perf_counter() - start
    return devices * sessions * steps / elapsed


def coverage(policy: str, sessions: int, steps: int) -> tuple[int, int, float]:
    """(templates reached, total steps, share of no-op steps) over every app at the same budget."""
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp)) as store:
        cfg = ExploreConfig(steps=steps, policy=policy)
        dev = SimDevice("sim-0", seed=0)
        for app in user_packages():
            explore_app(
                store,
                dev,
                run_id="cov",
                app=app,
                session_indices=range(sessions),
                run_seed=3,
                cfg=cfg,
                text=TEXT,
            )
        repo = ExplorationRepo(store)
        states = repo.gt_states("cov")
        noop = repo.noop_share("cov") or 0.0
        return len({template_of(s) for s in states}), sessions * steps * len(user_packages()), noop


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="smaller budgets")
    args = parser.parse_args()
    sessions, steps = (1, 10) if args.quick else (2, 10)
    one = throughput(1, sessions, steps, 1.0)
    four = throughput(4, sessions, steps, 1.0)
    print(f"throughput with latency model: 1 device {one:.2f} steps/s, 4 devices {four:.2f} steps/s")
    print(f"scaling 4 vs 1 devices: {four / one:.2f}x (target >= 3.2x)")
    cov_sessions = 3 if args.quick else 5
    random_t, budget, random_noop = coverage("random", cov_sessions, 10)
    frontier_t, _, frontier_noop = coverage("frontier", cov_sessions, 10)
    print(
        f"coverage at {budget} steps: random walk {random_t} templates (no-op steps {random_noop:.1%}), "
        f"frontier {frontier_t} templates (no-op steps {frontier_noop:.1%})"
    )
    print(f"no-op step share of the default walk: {random_noop:.1%} (target < 10%)")
    print(f"frontier / random coverage: {frontier_t / max(1, random_t):.2f}x (target >= 1.3x)")


if __name__ == "__main__":
    main()
