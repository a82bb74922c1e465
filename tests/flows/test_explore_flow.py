"""The exploration flow on a real temporary Prefect server: shards, task runs, rerun of failures."""

from __future__ import annotations

import asyncio

import pytest
from typer.testing import CliRunner

from flows.sharding import ShardsFailed
from openmobile_cli.main import app
from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError
from openmobile_core.explore.session import SessionSpec
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.runs import RunRepo
from tasks.runtime import close_all, store_for

pytestmark = [pytest.mark.prefect, pytest.mark.slow]
APPS = ["com.android.settings", "com.google.android.deskclock", "com.google.android.contacts"]


@pytest.fixture(autouse=True)
def _fresh_runtime():
    yield
    close_all()


def _settings(data_dir, **extra) -> Settings:
    base = {"data_dir": str(data_dir), "orchestration": {"retries": 1, "retry_delay": 0.0}}
    for key, value in extra.items():
        base[key] = value
    return Settings.model_validate(base)


def _task_runs(flow_run_id: str) -> list:
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterId, TaskRunFilter

    async def fetch():
        async with get_client() as client:
            return await client.read_task_runs(
                flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=[flow_run_id])),
                task_run_filter=TaskRunFilter(),
            )

    return asyncio.run(fetch())


def test_explore_flow_one_task_run_per_shard_and_idempotent(prefect_server, data_dir):
    from prefect import flow as prefect_flow  # noqa: F401 - the server fixture must be up first

    from flows.explore import explore_flow

    settings = _settings(data_dir, devices={"spec": "sim:2"})
    state = explore_flow(
        run="r1",
        apps=APPS,
        sessions_per_app=2,
        steps=4,
        config=settings.model_dump(mode="json"),
        return_state=True,
    )
    summary = state.result()
    assert sorted(summary["done"]) == sorted(APPS) and not summary["failed"], summary
    store = store_for(data_dir)
    repo = ExplorationRepo(store)
    stats = {r["app"]: r for r in repo.app_summary("r1")}
    assert all(stats[a]["sessions"] == 2 and stats[a]["transitions"] == 8 for a in APPS)
    for _tid, from_sha, to_sha, _app in repo.transitions_with_blobs("r1"):
        assert from_sha and to_sha and store.blobs.exists(from_sha) and store.blobs.exists(to_sha)
    runs = _task_runs(str(state.state_details.flow_run_id))
    names = sorted(r.name for r in runs if r.name.startswith("explore:"))
    assert names == sorted(f"explore:{a}" for a in APPS)
    shards = RunRepo(store).shards(run_id="r1", stage="explore")
    assert {s.status for s in shards} == {"done"} and all(s.flow_run_id for s in shards)
    before = store.table_counts()
    again = explore_flow(
        run="r1", apps=APPS, sessions_per_app=2, steps=4, config=settings.model_dump(mode="json")
    )
    assert sorted(again["skipped"]) == sorted(APPS)
    assert store.table_counts() == before


def test_disconnects_fail_shards_and_rerun_completes_them(prefect_server, data_dir, tmp_path):
    cfg = tmp_path / "faulty.yaml"
    cfg.write_text(
        f"data_dir: {data_dir}\norchestration:\n  retries: 1\n  retry_delay: 0\n"
        "devices:\n  spec: sim:2\n  sim:\n    disconnect_rate: 0.2\n"
    )
    runner = CliRunner()
    args = [
        "--config",
        str(cfg),
        "--seed",
        "7",
        "explore",
        "--apps",
        ",".join(APPS),
        "--sessions",
        "3",
        "--steps",
        "5",
        "--run",
        "r1",
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 1, result.output
    assert "failed" in result.output and "rerun --failed" in result.output
    close_all()
    status = runner.invoke(app, ["--data-dir", str(data_dir), "status", "--run", "r1", "--json"])
    rows = __import__("json").loads(status.output)
    failed = [r for r in rows if r["status"] == "failed"]
    assert failed and all("Disconnected" in (r["last_error"] or "") for r in failed)
    store = store_for(data_dir)
    # No half-written session: every transition belongs to a complete session.
    orphans = (
        store.cursor()
        .execute(
            "SELECT count(*) FROM transitions t WHERE NOT EXISTS (SELECT 1 FROM sessions s WHERE s.id = t.session_id)"
        )
        .fetchone()[0]
    )
    assert orphans == 0
    close_all()
    healthy = tmp_path / "healthy.yaml"
    healthy.write_text(f"data_dir: {data_dir}\ndevices:\n  spec: sim:2\n")
    result = runner.invoke(app, ["--config", str(healthy), "rerun", "--failed", "--run", "r1"])
    assert result.exit_code == 0, result.output
    close_all()
    rows = __import__("json").loads(
        runner.invoke(app, ["--data-dir", str(data_dir), "status", "--run", "r1", "--json"]).output
    )
    assert {r["status"] for r in rows} == {"done"}
    # Each explore shard reports its no-op steps (next screen equal to the screen) of all its steps.
    assert all(r["noop_steps"][1] == 15 and 0 <= r["noop_steps"][0] <= 15 for r in rows), rows
    store = store_for(data_dir)
    stats = {r["app"]: r for r in ExplorationRepo(store).app_summary("r1")}
    assert all(stats[a]["sessions"] == 3 and stats[a]["transitions"] == 15 for a in APPS)
    # One seed per run: the rerun (no --seed) seeded its sessions from the run's seed 7, not 0.
    seeds = store.cursor().execute("SELECT app, session_index, seed FROM sessions").fetchall()
    assert len(seeds) == 9 and all(seed == SessionSpec("r1", a, i, 5, 7).seed for a, i, seed in seeds)
    assert RunRepo(store).get_run("r1")["seed"] == 7


def test_global_concurrency_limit_is_required_and_used(prefect_server, data_dir):
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.actions import GlobalConcurrencyLimitCreate

    from flows.explore import explore_flow

    settings = _settings(
        data_dir,
        devices={"spec": "sim:2"},
        orchestration={"retries": 0, "retry_delay": 0, "global_concurrency": True, "host": "lab-1"},
    )
    config = settings.model_dump(mode="json")
    # strict: without the limit on the server the shard fails loudly instead of running unbounded.
    # The stage's flow run ends Failed (never Completed with a failed shard inside).
    with pytest.raises(ShardsFailed) as caught:
        explore_flow(run="gcl", apps=APPS[:1], sessions_per_app=1, steps=2, config=config)
    summary = caught.value.summary
    assert list(summary["failed"]) == APPS[:1] and not summary["done"]
    assert "devices-lab-1-sim-2" in summary["failed"][APPS[0]]

    async def create() -> None:
        async with get_client() as client:
            await client.create_global_concurrency_limit(
                GlobalConcurrencyLimitCreate(name="devices-lab-1-sim-2", limit=2)
            )

    asyncio.run(create())
    summary = explore_flow(run="gcl", apps=APPS[:2], sessions_per_app=1, steps=2, config=config)
    assert sorted(summary["done"]) == sorted(APPS[:2]) and not summary["failed"], summary


def test_a_larger_budget_extends_the_shard_and_other_changes_are_refused(prefect_server, data_dir):
    from flows.explore import explore_flow

    config = _settings(data_dir, devices={"spec": "sim:1"}).model_dump(mode="json")
    app_ = APPS[:1]
    first = explore_flow(run="x1", apps=app_, sessions_per_app=1, steps=3, config=config)
    assert list(first["done"]) == app_
    store = store_for(data_dir)
    runs = RunRepo(store)
    # More sessions: the shard runs again, adds the missing session, and says so truthfully.
    more = explore_flow(run="x1", apps=app_, sessions_per_app=2, steps=3, config=config)
    assert list(more["done"]) == app_ and not more["skipped"]
    (shard,) = runs.shards(run_id="x1", stage="explore")
    assert shard.status == "done" and shard.params["sessions"] == 2 and shard.params["steps"] == 3
    assert ExplorationRepo(store).app_summary("x1")[0]["sessions"] == 2
    before = store.table_counts()
    # Fewer sessions, or other steps: refused before any task runs, nothing changes.
    for kwargs in ({"sessions_per_app": 1, "steps": 3}, {"sessions_per_app": 2, "steps": 4}):
        with pytest.raises(ConfigError, match=r"shrink|cannot change"):
            explore_flow(run="x1", apps=app_, config=config, **kwargs)
    assert store.table_counts() == before and runs.shards(run_id="x1")[0].params["sessions"] == 2


def test_rerun_runs_each_failed_shard_with_its_own_params(prefect_server, data_dir):
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("p1", {}, seed=4)
    own = {APPS[0]: {"sessions": 1, "steps": 2, "policy": "random"}, APPS[1]: {"sessions": 2, "steps": 4}}
    for app_, params in own.items():
        runs.mark_failed(runs.ensure_shard("p1", "explore", app_, params=params), "DeviceDisconnectedError")
    close_all()
    result = CliRunner().invoke(app, ["--data-dir", str(data_dir), "rerun", "--failed", "--run", "p1"])
    assert result.exit_code == 0, result.output
    store = store_for(data_dir)
    rows = store.cursor().execute(
        "SELECT app, count(*), min(steps), max(steps), min(seed) FROM sessions GROUP BY app"
    )
    got = {r[0]: r[1:4] for r in rows.fetchall()}
    assert got == {APPS[0]: (1, 2, 2), APPS[1]: (2, 4, 4)}
    assert {s.app: s.status for s in RunRepo(store).shards(run_id="p1")} == {a: "done" for a in own}


def test_explore_on_adb_auto_honours_adbs_own_port_variable(prefect_server, data_dir, monkeypatch):
    import adbutils._adb

    from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids

    monkeypatch.setattr(adbutils._adb, "adb_path", lambda *a, **k: pytest.fail("tried a real adb"))
    server = FakeAdbServer(sim_androids(1, seed=2)).start()
    try:
        # What `openmobile sim serve` tells the user to do; OPENMOBILE_DEVICES__ADB_PORT is not set.
        monkeypatch.setenv("ANDROID_ADB_SERVER_PORT", str(server.port))
        args = ["--data-dir", str(data_dir), "explore", "--devices", "adb:auto", "--apps", APPS[0]]
        result = CliRunner().invoke(app, [*args, "--sessions", "1", "--steps", "2", "--run", "adb1"])
    finally:
        server.stop()
    assert result.exit_code == 0, result.output
    serials = store_for(data_dir).cursor().execute("SELECT DISTINCT device_serial FROM sessions").fetchall()
    assert serials == [("emulator-5554",)]
