"""The whole pipeline at the paper's scale (≈ 2.8K accepted instructions, ≈ 34K rollout steps) with
the offline backend on simulated devices, or a fraction of it (``--scale``): wall time per stage,
steps per second, peak RSS, DuckDB size, blob bytes, and the top functions by cumulative time.

Every stage is the real flow (``pipeline_flow`` with one stage switched on at a time, so each gets
its own wall time) on Prefect's ephemeral server, over the simulated phone's 8 user apps (the
simulator has no more; the paper had 20, so each app carries 2.5x the paper's per-app share of the
instructions). Budgets are derived from the scale: accepted tasks per app (``synthesis.cap_per_app``),
candidate screens per app, exploration sessions; one error-intervention trajectory per accepted task.
``--scale 1`` is the full size; a small scale is for extrapolation (per-stage throughputs printed).

    HF_HUB_OFFLINE=1 .venv/bin/python benchmarks/bench_paper_scale.py --scale 0.05 [--devices sim:2]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import math
import os
import pstats
import resource
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

for _key, _value in {
    "HF_HUB_OFFLINE": "1",
    "TRANSFORMERS_OFFLINE": "1",
    "HF_HUB_DISABLE_PROGRESS_BARS": "1",
    "TRANSFORMERS_VERBOSITY": "error",
    "LITELLM_LOCAL_MODEL_COST_MAP": "True",
    "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
    "DO_NOT_TRACK": "1",
    "PREFECT_LOGGING_LEVEL": "WARNING",
    # A fresh ephemeral server migrates its database first: on a busy 2-core machine that can
    # take longer than Prefect's default 20 s.
    "PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS": "180",
}.items():
    os.environ.setdefault(_key, _value)
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PAPER_TASKS = 2800  # accepted instructions (paper §4)
PAPER_STEPS = 34000  # rollout steps
APPS = 8  # the simulator's user apps
STEPS_PER_SESSION = 10  # explore.steps (the default)
# Exploration sessions per accepted task wanted: enough distinct screens to source the tasks
# (measured on the simulator: see docs/reliability/paper-scale.md).
SESSIONS_PER_TASK = 0.5
TASKS_PER_SCREEN = 3  # synthesis.max_tasks_per_screen (the default)

STAGES = ("explore", "memory", "synthesize", "rollout", "export", "analyze")
PROJECT = ("openmobile_core", "flows", "tasks")


def budgets(scale: float) -> dict[str, int]:
    """The per-app budgets for ``scale`` of the paper's dataset."""
    per_app = max(2, math.ceil(PAPER_TASKS * scale / APPS))
    return {
        "tasks_per_app": per_app,
        # Synthesis keeps screens of several templates and filters some tasks out: twice the
        # screens the tasks need at three a screen.
        "screens_per_app": max(4, math.ceil(2 * per_app / TASKS_PER_SCREEN)),
        "sessions_per_app": max(2, math.ceil(per_app * SESSIONS_PER_TASK)),
    }


class ThreadProfiles:
    """cProfile in every thread started while on (Prefect runs tasks in worker threads), summed."""

    def __init__(self) -> None:
        self.profiles: list[cProfile.Profile] = []
        self._lock = threading.Lock()

    def _start(self, *_: Any) -> None:
        sys.setprofile(None)
        profile = cProfile.Profile()
        with self._lock:
            self.profiles.append(profile)
        profile.enable()

    def __enter__(self) -> ThreadProfiles:
        threading.setprofile(self._start)
        self._main = cProfile.Profile()
        self.profiles.append(self._main)
        self._main.enable()
        return self

    def __exit__(self, *exc: object) -> None:
        self._main.disable()
        threading.setprofile(None)  # type: ignore[arg-type]

    def stats(self) -> pstats.Stats:
        stats = pstats.Stats(self._main)
        for p in self.profiles[1:]:
            try:
                stats.add(p)
            except TypeError:  # a thread that never ran Python code under the profiler
                pass
        return stats


def top_functions(stats: pstats.Stats, n: int = 5) -> tuple[list[str], list[str]]:
    """The ``n`` project functions with the most cumulative time (the stage drivers excluded: flows
    and tasks wrap everything), and the ``n`` functions of any module with the most own time."""
    rows = stats.stats  # type: ignore[attr-defined]
    own = sorted(rows.items(), key=lambda kv: kv[1][2], reverse=True)[:n]

    def name(func: tuple[str, int, str]) -> str:
        path, line, fn = func
        for root in (*PROJECT, "site-packages/"):
            if root in path:
                path = path[path.index(root) :].removeprefix("site-packages/")
                break
        return f"{path}:{line}({fn})"

    core = [(f, v) for f, v in rows.items() if "/openmobile_core/" in f[0] and not f[2].startswith("<")]
    cumulative = sorted(core, key=lambda kv: kv[1][3], reverse=True)
    # A call chain repeats its cumulative time at each level: show distinct figures.
    shown: list[str] = []
    seen_times: list[float] = []
    for func, v in cumulative:
        if any(abs(v[3] - t) < 0.01 * max(t, 1e-9) for t in seen_times):
            continue
        seen_times.append(v[3])
        shown.append(f"{v[3]:9.1f} s cum  {v[0]:>9} calls  {name(func)}")
        if len(shown) >= n:
            break
    return shown, [f"{v[2]:9.1f} s own  {v[0]:>9} calls  {name(f)}" for f, v in own]


def dir_bytes(root: Path) -> tuple[int, int]:
    """(bytes, files) under ``root``."""
    total = files = 0
    for dirpath, _, names in os.walk(root):
        for n in names:
            total += (Path(dirpath) / n).stat().st_size
            files += 1
    return total, files


def counts(data_dir: Path, run: str) -> dict[str, int]:
    from openmobile_core.store import Store

    with Store(data_dir) as store:
        return {
            "sessions": store.count("sessions", "run_id = ?", [run]),
            "observations": store.count("observations", "run_id = ?", [run]),
            "screens": store.count("screens", "run_id = ?", [run]),
            "tasks": store.count("tasks", "run_id = ?", [run]),
            "accepted": store.count("tasks", "run_id = ? AND status = 'accepted'", [run]),
            "trajectories": store.count("trajectories", "run_id = ?", [run]),
            "steps": store.count("steps", "run_id = ?", [run]),
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=0.05, help="fraction of the paper's dataset (1: full)")
    parser.add_argument("--devices", default="sim:2", help="device pool (sim:N; 2 cores: sim:2)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--data-dir", type=Path, default=None, help="keep the data here (default: a temp dir)"
    )
    parser.add_argument(
        "--planner-budget", type=int, default=None, help="rollout.planner_budget (default: the config's)"
    )
    parser.add_argument("--no-profile", action="store_true", help="no cProfile (its overhead is ~1.3x)")
    parser.add_argument("--json", type=Path, default=None, help="also write the figures here as JSON")
    args = parser.parse_args()
    if not 0 < args.scale <= 1:
        parser.error("--scale is a fraction in (0, 1]")

    with tempfile.TemporaryDirectory(prefix="paper-scale-") as tmp:
        data_dir = args.data_dir or Path(tmp) / "data"
        if "PREFECT_HOME" not in os.environ and "PREFECT_API_URL" not in os.environ:
            # A private ephemeral server: nothing of this run lands in ~/.prefect.
            (Path(tmp) / "prefect").mkdir()
            os.environ["PREFECT_HOME"] = str(Path(tmp) / "prefect")
        run_bench(args, data_dir)


def run_bench(args: argparse.Namespace, data_dir: Path) -> None:
    from flows.pipeline import PipelineParams, StageBudgets, StageSwitches, pipeline_flow
    from openmobile_core.config import Settings
    from openmobile_core.sim.apps import user_packages
    from tasks.runtime import close_all

    b = budgets(args.scale)
    run = "paper"
    settings = Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "seed": args.seed,
            "devices": {"spec": args.devices},
            "explore": {"steps": STEPS_PER_SESSION},
            "synthesis": {
                "cap_per_app": b["tasks_per_app"],
                "max_screens_per_app": b["screens_per_app"],
            },
            "orchestration": {"retry_delay": 0.0},
            **({"rollout": {"planner_budget": args.planner_budget}} if args.planner_budget else {}),
        }
    )
    config = settings.model_dump(mode="json")
    apps = user_packages()
    print(
        f"paper scale x{args.scale:g}: {len(apps)} apps, {b['sessions_per_app']} sessions x "
        f"{STEPS_PER_SESSION} steps per app, <= {b['screens_per_app']} source screens and "
        f"<= {b['tasks_per_app']} accepted tasks per app (target {PAPER_TASKS * args.scale:.0f} tasks, "
        f"~{PAPER_STEPS * args.scale:.0f} steps), devices {args.devices}, planner budget "
        f"{settings.rollout.planner_budget}, {os.cpu_count()} cores (load {os.getloadavg()[0]:.1f}), "
        f"profile {'off' if args.no_profile else 'on'}",
        flush=True,
    )
    walls: dict[str, float] = {}
    cpus: dict[str, float] = {}
    profiles = None if args.no_profile else ThreadProfiles()
    started = time.perf_counter()
    try:
        if profiles is not None:
            profiles.__enter__()
        for stage in STAGES:
            switches = {s: s == stage for s in ("explore", "memory", "synthesize", "rollout", "export")}
            switches["analyze"] = stage == "analyze"
            params = PipelineParams(
                run=run,
                apps=apps,
                seed=args.seed,
                stages=StageSwitches(**switches),
                budgets=StageBudgets(sessions_per_app=b["sessions_per_app"], steps=STEPS_PER_SESSION),
            )
            t0, c0 = time.perf_counter(), _cpu()
            pipeline_flow(params=params, config=config)
            walls[stage], cpus[stage] = time.perf_counter() - t0, _cpu() - c0
            print(f"  {stage:<11} {walls[stage]:8.1f} s wall {cpus[stage]:8.1f} s CPU", flush=True)
    finally:
        if profiles is not None:
            profiles.__exit__()
        close_all()
    total = time.perf_counter() - started
    report(args, data_dir, run, walls, cpus, total, profiles)


def _cpu() -> float:
    """CPU seconds of this process so far (all threads): on a shared machine the figure that does
    not depend on what else runs."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def report(
    args: argparse.Namespace,
    data_dir: Path,
    run: str,
    walls: dict[str, float],
    cpus: dict[str, float],
    total: float,
    profiles: ThreadProfiles | None,
) -> None:
    c = counts(data_dir, run)
    db = sum(p.stat().st_size for p in data_dir.glob("openmobile.duckdb*"))
    blob_bytes, blob_files = dir_bytes(data_dir / "blobs")
    rss_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    rss_children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    explore_steps = c["observations"]
    figures: dict[str, Any] = {
        "scale": args.scale,
        "devices": args.devices,
        "profile": profiles is not None,
        "wall_s": {**walls, "total": total},
        "cpu_s": {**cpus, "total": sum(cpus.values())},
        "counts": c,
        "explore_steps_per_s": explore_steps / walls["explore"] if walls.get("explore") else None,
        "rollout_steps_per_s": c["steps"] / walls["rollout"] if walls.get("rollout") else None,
        "peak_rss_mb": rss_self,
        "peak_rss_children_mb": rss_children,
        "duckdb_bytes": db,
        "blob_bytes": blob_bytes,
        "blob_files": blob_files,
    }
    print(
        f"\ntotal {total:.1f} s wall ({total / 60:.1f} min), {sum(cpus.values()):.1f} s CPU; load average "
        f"now {os.getloadavg()[0]:.1f}"
    )
    print(
        "counts: "
        + ", ".join(f"{k} {v}" for k, v in c.items())
        + f" (paper: {PAPER_TASKS} accepted, {PAPER_STEPS} steps)"
    )
    print(
        f"explore {figures['explore_steps_per_s'] or 0:.1f} observations/s, rollout "
        f"{figures['rollout_steps_per_s'] or 0:.1f} steps/s"
    )
    print(f"peak RSS {rss_self:.0f} MB (children {rss_children:.0f} MB)")
    print(f"DuckDB {db / 2**20:.1f} MB, blobs {blob_bytes / 2**20:.1f} MB in {blob_files} files")
    if args.scale < 1:
        # Each stage's work grows with the tasks (explore with the sessions, rollout with the
        # trajectories), so its time is extrapolated linearly; the fixed costs (the Prefect server,
        # loading the embedding model) make this an overestimate.
        full = {s: w / args.scale for s, w in walls.items()}
        full_cpu = {s: c / args.scale for s, c in cpus.items()}
        figures["extrapolated_full_s"], figures["extrapolated_full_cpu_s"] = full, full_cpu
        print(
            "extrapolated to the full size (linear in the scale): "
            + ", ".join(f"{s} {w / 60:.1f} min" for s, w in full.items())
            + f"; total {sum(full.values()) / 60:.1f} min wall, {sum(full_cpu.values()) / 60:.1f} min CPU"
        )
    if profiles is not None:
        cumulative, own = top_functions(profiles.stats())
        figures["top_cumulative"], figures["top_own"] = cumulative, own
        print("\ntop 5 core functions by cumulative time (all threads; nested calls overlap):")
        print("\n".join(cumulative))
        print("top 5 functions by own time:")
        print("\n".join(own))
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
