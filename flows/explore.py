"""The exploration flow: one task run per app shard over the device pool.

A shard's params (``sessions``, ``steps``, ``policy`` and the walk's weights) say what its data is.
Asked again with a larger session budget it is extended (the new sessions run, params updated); any
other change (fewer sessions, other steps, policy or weights) is refused: start a new run instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from prefect import flow, get_run_logger
from prefect.task_runners import ThreadPoolTaskRunner

from flows.entry import configure_process, flow_settings, run_settings
from flows.naming import flow_run_namer, shard_tags, tag_flow_run
from flows.sharding import ShardPlan, collect, finish, open_shards, plan_shards, publish_table
from openmobile_core.config import ExploreConfig, Settings
from openmobile_core.device.pool import app_labels
from openmobile_core.errors import ConfigError
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.runs import RunRepo, validate_run_name
from tasks.explore import explore_app_task
from tasks.retry import with_retries
from tasks.runtime import pool_for, store_for

STAGE = "explore"
# What defines a shard's data besides its session budget (ExploreConfig field names).
DEFINING = ("steps", "policy", "element_weight", "scroll_weight", "back_weight", "long_press_ratio")


def explore_params(cfg: ExploreConfig) -> dict[str, Any]:
    return {"sessions": cfg.sessions_per_app, **{k: getattr(cfg, k) for k in DEFINING}}


def reconcile_params(app: str, recorded: dict[str, Any], asked: dict[str, Any]) -> dict[str, Any]:
    """Extend a shard to a larger session budget; refuse any other change (see the module doc)."""
    changed = [k for k in DEFINING if k in recorded and k in asked and recorded[k] != asked[k]]
    if changed:
        was = ", ".join(f"{k} {recorded[k]!r}" for k in changed)
        now = ", ".join(f"{k} {asked[k]!r}" for k in changed)
        raise ConfigError(
            f"explore shard {app} was explored with {was}; it cannot change to {now} "
            "(start a new run with --run NAME)"
        )
    had, wants = int(recorded.get("sessions", 0)), int(asked["sessions"])
    if wants < had:
        raise ConfigError(
            f"explore shard {app} has {had} sessions; {wants} would shrink it "
            f"(ask for {had} or more to extend it, or start a new run with --run NAME)"
        )
    return {**recorded, "sessions": wants}


def shard_settings(settings: Settings, params: dict[str, Any]) -> Settings:
    """The settings a shard runs with: its own params over the invocation's."""
    overrides = {f"explore.{k}": params[k] for k in DEFINING if k in params}
    overrides["explore.sessions_per_app"] = params.get("sessions")
    return settings.with_overrides(overrides)


@dataclass(frozen=True, slots=True)
class ExplorePlan:
    settings: Settings  # with the run's seed
    labels: dict[str, str]  # package → label, in the order asked
    shards: ShardPlan

    @property
    def sessions(self) -> int:
        """Sessions the run will hold for these apps once the plan is done."""
        todo = {w.app: int(w.params["sessions"]) for w in self.shards.todo}
        return sum(todo.get(a, self.settings.explore.sessions_per_app) for a in self.labels)


def plan_explore(
    settings: Settings,
    run: str,
    apps: str | list[str] | None = None,
    seed: int | None = None,
    shard_params: dict[str, dict[str, Any]] | None = None,
) -> ExplorePlan:
    """Check everything before any work starts: the run name and seed, the apps (known to the pool),
    and each shard's params against what it recorded. Writes nothing; raises ``OpenMobileError``."""
    validate_run_name(run)
    wanted = settings.explore.apps if apps is None else apps
    labels = app_labels(settings.devices.spec, settings.devices, wanted)
    settings = run_settings(settings, run, seed)  # opens the store: after the checks that need none
    asked = {app: (shard_params or {}).get(app) or explore_params(settings.explore) for app in labels}
    shards = plan_shards(RunRepo(store_for(settings.data_dir)), run, STAGE, asked, reconcile_params)
    return ExplorePlan(settings, labels, shards)


def _share(part: int, total: int) -> str:
    return f"{part}/{total} ({part / total:.0%})" if total else "0/0"


@flow(
    name="explore",
    flow_run_name=flow_run_namer("explore"),
    task_runner=ThreadPoolTaskRunner(max_workers=16),
    log_prints=True,
)
def explore_flow(
    run: str,
    apps: list[str] | None = None,
    sessions_per_app: int | None = None,
    steps: int | None = None,
    devices: str | None = None,
    policy: str | None = None,
    seed: int | None = None,
    config: dict[str, Any] | None = None,
    shard_params: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Explore ``apps`` (default: ``explore.apps``; ``all`` is every app the pool knows) for
    ``sessions_per_app`` sessions.

    ``config`` is the effective configuration (as JSON data) read by the entry point; the other
    parameters override it. ``seed`` is the seed asked for explicitly (an existing run keeps its
    own; a different one is refused). ``shard_params`` (app → recorded params) runs those shards
    with their own parameters (``rerun`` passes them). Shards done with the same params are skipped.
    """
    settings = flow_settings(config).with_overrides(
        {
            "explore.sessions_per_app": sessions_per_app,
            "explore.steps": steps,
            "explore.policy": policy,
            "devices.spec": devices,
        }
    )
    configure_process(settings)
    plan = plan_explore(settings, run, apps, seed, shard_params)
    tag_flow_run(run, STAGE)
    settings = plan.settings
    store = store_for(settings.data_dir)
    runs = RunRepo(store)
    runs.ensure_run(run, settings.model_dump(mode="json"), settings.seed)
    open_shards(runs, plan.shards)
    pool = pool_for(settings.devices, settings.seed)
    explore = settings.explore
    get_run_logger().info(
        f"explore run {run} (seed {settings.seed}): {len(plan.labels)} apps × {explore.sessions_per_app} "
        f"sessions × {explore.steps} steps on {pool.size} device(s) ({settings.devices.spec}), "
        f"policy {explore.policy}"
    )
    task = with_retries(explore_app_task, settings.orchestration)
    futures = {}
    for work in plan.shards.todo:
        one = shard_settings(settings, work.params)
        with shard_tags(run, STAGE, work.app):
            futures[work.app] = task.submit(run, work.app, work.shard_id, one.explore.sessions_per_app, one)

    summary = collect(STAGE, run, futures, list(plan.shards.skipped))
    stats = {r["app"]: r for r in ExplorationRepo(store).app_summary(run)}
    rows = []
    for app in plan.labels:
        r = stats.get(app, {})
        rows.append(
            {
                "app": app,
                "status": "failed" if app in summary.failed else "done",
                "sessions": r.get("sessions", 0),
                "transitions": r.get("transitions", 0),
                "distinct elements": r.get("distinct_elements", 0),
                "left app": r.get("left_app", 0),
                "no-op steps": _share(r.get("noop_steps", 0), r.get("transitions", 0)),
                "failures": summary.failed.get(app, "")[:200],
            }
        )
    publish_table(STAGE, run, rows, store)
    noop = ExplorationRepo(store).noop_share(run)
    if noop is not None:
        get_run_logger().info(f"explore run {run}: {noop:.1%} of steps changed nothing (no-op steps)")
    return finish(summary.as_dict())
