"""The exploration flow: one task run per app shard over the device pool."""

from __future__ import annotations

from typing import Any

from prefect import flow
from prefect.task_runners import ThreadPoolTaskRunner

from flows.sharding import collect, publish_table
from openmobile_core.config import Settings
from openmobile_core.sim.apps import user_packages
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.runs import RunRepo
from tasks.explore import explore_app_task
from tasks.runtime import pool_for, store_for

STAGE = "explore"


def resolve_apps(apps: str | list[str] | None) -> list[str]:
    if apps is None or apps == "all" or apps == ["all"]:
        return user_packages()
    if isinstance(apps, str):
        apps = [a.strip() for a in apps.split(",") if a.strip()]
    return list(apps)


def _share(part: int, total: int) -> str:
    return f"{part}/{total} ({part / total:.0%})" if total else "0/0"


@flow(name="explore", task_runner=ThreadPoolTaskRunner(max_workers=16), log_prints=True)
def explore_flow(
    run: str,
    apps: list[str] | None = None,
    sessions_per_app: int | None = None,
    steps: int | None = None,
    devices: str | None = None,
    policy: str | None = None,
    seed: int | None = None,
    config: dict[str, Any] | None = None,
    force: bool = False,
) -> dict[str, Any]:
    """Explore ``apps`` (default: every app of the simulated phone) for ``sessions_per_app`` sessions.

    ``config`` is the effective configuration (as JSON data) read by the entry point; the other
    parameters override it. Shards already done are skipped unless ``force``.
    """
    settings = Settings.model_validate(config or {}).with_overrides(
        {
            "explore.sessions_per_app": sessions_per_app,
            "explore.steps": steps,
            "explore.policy": policy,
            "devices.spec": devices,
            "seed": seed,
        }
    )
    explore = settings.explore
    targets = resolve_apps(apps if apps is not None else explore.apps)
    store = store_for(settings.data_dir)
    runs = RunRepo(store)
    runs.ensure_run(run, settings.model_dump(mode="json"), settings.seed)
    pool = pool_for(settings.devices, settings.seed)
    print(
        f"explore run {run}: {len(targets)} apps × {explore.sessions_per_app} sessions × "
        f"{explore.steps} steps on {pool.size} device(s) ({settings.devices.spec}), policy {explore.policy}"
    )
    futures = {}
    skipped = []
    for app in targets:
        params = {"sessions": explore.sessions_per_app, "steps": explore.steps, "policy": explore.policy}
        shard = runs.ensure_shard(run, STAGE, app, params=params)
        existing = runs.shard(shard)
        if existing is not None and existing.status == "done" and not force:
            skipped.append(app)
            continue
        futures[app] = explore_app_task.with_options(
            retries=settings.orchestration.retries,
            retry_delay_seconds=[
                settings.orchestration.retry_delay * 2**i
                for i in range(max(1, settings.orchestration.retries))
            ],
        ).submit(run, app, shard, explore.sessions_per_app, settings)

    summary = collect(STAGE, run, futures, skipped)
    stats = {r["app"]: r for r in ExplorationRepo(store).app_summary(run)}
    rows = []
    for app in targets:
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
    publish_table(STAGE, run, rows)
    noop = ExplorationRepo(store).noop_share(run)
    if noop is not None:
        print(f"explore run {run}: {noop:.1%} of steps changed nothing (no-op steps)")
    return summary.as_dict()
