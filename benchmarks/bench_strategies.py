"""The paper's Table 5, measured: all four rollout strategies on the same accepted tasks (offline
recipes, goals validated on each task's initial phone) on the simulated phone with the offline
backend, printing the strategy table (success by source, verified success, ER per trajectory, steps
per trajectory, interventions) and the wall time per strategy.

The paper counted ER by hand on 50 trajectories (expert 0.42, self-evolution 0.10, random switch
0.64, error intervention 1.56); here every step is annotated from the planner's ground-truth
distance to the goal. Run: ``.venv/bin/python benchmarks/bench_strategies.py [--per-app N]
[--budget B]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.config import RolloutConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.rollout.summary import format_table, strategy_table
from openmobile_core.store import Store
from openmobile_core.store.records.rollout import STRATEGIES
from openmobile_core.store.rollout import TrajectoryRepo
from tests.unit.test_rollout_stage import RUN, plant_tasks, roll


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--per-app", type=int, default=5, help="accepted tasks per app (8 apps)")
    parser.add_argument("--budget", type=int, default=RolloutConfig().planner_budget, help="planner budget")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp)) as store:
        tasks = plant_tasks(store, per_app=args.per_app)
        ids = [t for ts in tasks.values() for t in ts]
        device = SimDevice("sim-0", seed=11)
        print(f"{len(ids)} accepted tasks over {len(tasks)} apps, planner budget {args.budget}")
        for strategy in STRATEGIES:
            started = time.perf_counter()
            results = roll(store, device, tasks, RolloutConfig(strategy=strategy, planner_budget=args.budget))
            steps = sum(r.steps for r in results)
            wall = time.perf_counter() - started
            print(f"  {strategy:18} {wall:6.1f} s, {steps} steps ({steps / wall:.1f} steps/s)")
        print(format_table(strategy_table(TrajectoryRepo(store), RUN, ids)))
        print("paper (Table 5, by hand on 50 trajectories): ER/trajectory expert 0.42, self-evolution 0.10, "
              "random switch 0.64, error intervention 1.56")  # fmt: skip


if __name__ == "__main__":
    main()
