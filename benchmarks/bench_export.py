"""Export throughput at 10k steps: samples per second per format, as a ratio to reading the same
trajectories and steps from the store (the floor any export pays), and bytes written against the
screenshots' size (a per-step copy would write every step's PNG; hard links and content-addressed
names write none). Screens are real simulated-phone PNGs, reused across steps as a run's are.
Run: ``.venv/bin/python benchmarks/bench_export.py [steps]``; building the 10k-step run takes most
of the time (``TrajectoryRepo.replace`` per trajectory), the exports themselves seconds.
"""

from __future__ import annotations

import random
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.device.sim import SimDevice
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.run import export_run
from openmobile_core.store import Store
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import StepRecord, TrajectoryRecord, trajectory_id
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.ui.actions import Action

APPS = ("com.android.settings", "com.google.android.contacts", "org.tasks", "net.gsantner.markor")
STEPS_PER_TRAJECTORY = 10
EXPERT = Producer("offline", "offline:planner", "mobile_use_step", "1")
LEARNER = Producer("offline", "offline:noisy", "mobile_use_step", "1")


def screens(n: int) -> list[tuple[bytes, tuple[int, int]]]:
    out = []
    for i in range(n):
        device = SimDevice(seed=i)
        device.launch_app(APPS[i % len(APPS)])
        out.append((device.screenshot(), device.screen_size()))
    return out


def build(store: Store, total_steps: int) -> None:
    RunRepo(store).ensure_run("bench", {"bench": True}, 0)
    shas = [(store.blobs.put(png), size) for png, size in screens(40)]
    rng = random.Random(0)
    repo = TrajectoryRepo(store)
    for k in range(total_steps // STEPS_PER_TRAJECTORY):
        app = APPS[k % len(APPS)]
        tid = trajectory_id("bench", f"task-{k}", "error_intervention", 0)
        steps = []
        for i in range(STEPS_PER_TRAJECTORY):
            sha, size = rng.choice(shas)
            actor = "learner" if i < 3 else "expert"
            last = i == STEPS_PER_TRAJECTORY - 1
            action = (
                Action.terminate("success")
                if last
                else Action.click(rng.randrange(1000), rng.randrange(1000))
            )
            steps.append(
                StepRecord(
                    tid, i, actor, action, f"thinking about step {i} of task {k} " * 4, f"Step {i} done",
                    sha, size, EXPERT if actor == "expert" else LEARNER,
                    rewritten_thought=f"rewritten reasoning for step {i} " * 6 if actor == "expert" else None,
                    rewritten_conclusion=f"Do step {i}" if actor == "expert" else None,
                )
            )  # fmt: skip
        repo.replace(
            TrajectoryRecord(
                tid, "bench", f"task-{k}", app, "error_intervention", 0, "done", f"Do task {k} in {app}", 0,
                len(steps), "terminated", "offline:planner", "offline:noisy", agent_claimed_success=True,
                verified_success=True, success_source="checks", success=True, expert_steps=7, learner_steps=3,
            ),
            steps,
        )  # fmt: skip


def read_baseline(store: Store) -> float:
    repo = TrajectoryRepo(store)
    start = time.perf_counter()
    for t in repo.trajectories("bench"):
        repo.steps(t.id)
    return time.perf_counter() - start


def main() -> None:
    total = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "data") as store:
        start = time.perf_counter()
        build(store, total)
        print(f"built {total} steps in {time.perf_counter() - start:.1f}s")
        rows = store.cursor().execute("SELECT screenshot_sha FROM steps WHERE run_id = 'bench'").fetchall()
        shas = [r[0] for r in rows]
        per_step_png = sum(store.blobs.path(sha).stat().st_size for sha in shas)
        distinct_png = sum(store.blobs.path(sha).stat().st_size for sha in set(shas))
        baseline = read_baseline(store)
        print(
            f"baseline: reading {total} steps from the store {baseline:.2f}s ({total / baseline:,.0f} steps/s)"
        )
        for fmt in ("llamafactory", "jsonl", "parquet", "official"):
            start = time.perf_counter()
            s = export_run(store, "bench", ExportOptions(out=Path(tmp) / fmt, format=fmt))
            wall = time.perf_counter() - start
            print(
                f"{fmt:>12}: {s.samples} samples in {wall:.2f}s = {s.samples / wall:,.0f} samples/s "
                f"({wall / baseline:.1f}x the read baseline); {s.images} image files "
                f"({s.linked_images} hard-linked), bytes written {s.bytes_written:,} = "
                f"{s.bytes_written / per_step_png:.3f}x a per-step PNG copy ({per_step_png:,}), "
                f"{s.bytes_written / distinct_png:.2f}x the distinct screenshots ({distinct_png:,}; "
                "what is written is the text: the images are links)"
            )


if __name__ == "__main__":
    main()
