"""Several hosts on a real Prefect server: the `shard` deployment on work pool `openmobile-devices`,
two process workers in their own working directories, each with its own simulated phone and host
config; one pipeline run whose explore and rollout shards are split across them and come back through
shared storage; the same rows as a single-host run of the same params and seed; a re-ingest adds nothing."""

from __future__ import annotations

import contextlib
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from openmobile_core.config import Settings
from openmobile_core.store import Store
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.shard_files import OUTPUT_TABLES, ingest_shard_files, ingested, stage_family
from openmobile_core.store.shared import SharedStorage
from tests.fakes.prefect_server import api_of, running_server, running_worker, wait_for

pytestmark = [pytest.mark.prefect, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]
POOL = "openmobile-devices"
DEPLOYMENT = "shard/openmobile-shard"
HOSTS = ("host-a", "host-b")
APPS = ["com.android.settings", "org.tasks"]  # one shard per host and stage: workers take one each
COMPARED = ("sessions", "observations", "transitions", "tasks", "trajectories", "steps")
PARAMS = {
    "run": "r1",
    "apps": APPS,
    "seed": 3,
    "stages": {"export": False, "analyze": False},
    "budgets": {"sessions_per_app": 1, "steps": 4, "rollout_limit": 1},
}
# A small search per planned step: the default budget spends tens of seconds on a goal it cannot reach.
FAST_PLANNER = {"planner_budget": 300}
# A pipeline run in its own process against the server: it imports everything first, then starts
# when its go-file appears (the two-host run starts once both workers poll; the imports take seconds).
SCRIPT = """
import json, pathlib, sys, time
from flows.pipeline import PipelineParams, pipeline_flow
config, params, go = json.loads(open(sys.argv[1]).read()), json.loads(open(sys.argv[2]).read()), pathlib.Path(sys.argv[3])
deadline = time.monotonic() + 300
while not go.exists() and time.monotonic() < deadline:
    time.sleep(0.2)
pipeline_flow(params=PipelineParams.model_validate(params), config=config)
"""


def _register(server) -> None:
    """The pool and the `shard` deployment, as `openmobile deploy` would (module entrypoint, no image)."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.actions import WorkPoolCreate
    from prefect.deployments.runner import EntrypointType

    from flows.shard import shard_flow

    with api_of(server):
        # overwrite: a worker that started first created it (`prefect worker start --type process` does).
        with get_client(sync_client=True) as client:
            client.create_work_pool(WorkPoolCreate(name=POOL, type="process"), overwrite=True)
        deployment = shard_flow.to_deployment(
            "openmobile-shard",
            work_pool_name=POOL,
            entrypoint_type=EntrypointType.MODULE_PATH,
            tags=["openmobile"],
        )
        deployment.apply()


def _host_config(root: Path, host: str) -> Path:
    path = root / host / "openmobile.yaml"
    path.parent.mkdir(parents=True)
    config = {
        "data_dir": str(root / host / "data"),
        "devices": {"spec": "sim:1"},
        "orchestration": {"host": host},
    }
    path.write_text(yaml.safe_dump(config))
    return path


def _pipeline(server, root: Path, name: str, settings: Settings) -> subprocess.Popen:
    """Start the pipeline of ``settings`` in a subprocess; it runs once ``<root>/<name>.go`` exists."""
    (root / f"{name}.config.json").write_text(json.dumps(settings.model_dump(mode="json")))
    (root / f"{name}.params.json").write_text(json.dumps(PARAMS))
    log = (root / f"{name}.log").open("wb")
    files = [str(root / f"{name}.{part}") for part in ("config.json", "params.json", "go")]
    return subprocess.Popen(
        [sys.executable, "-c", SCRIPT, *files],
        env=server.env(PYTHONPATH=str(ROOT)),
        cwd=root,
        stdout=log,
        stderr=subprocess.STDOUT,
    )


def _finish(proc: subprocess.Popen, log: Path, timeout: float) -> None:
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    assert proc.returncode == 0, log.read_text()[-6000:]


def _counts(store: Store) -> dict[str, int]:
    return {t: store.count(t, "run_id = ?", ["r1"]) for t in COMPARED}


def _ids(store: Store, table: str) -> set[str]:
    return {r[0] for r in store.cursor().execute(f"SELECT id FROM {table} WHERE run_id = 'r1'").fetchall()}


def _settings(data_dir: Path, **extra) -> Settings:
    base = {"data_dir": str(data_dir), "devices": {"spec": "sim:1"}, "rollout": FAST_PLANNER}
    return Settings.model_validate({**base, "orchestration": {"retries": 0}, **extra})


def _worker_env(config: Path) -> dict[str, str]:
    return {"OPENMOBILE_CONFIG": str(config), "PYTHONPATH": str(ROOT)}


@pytest.fixture(scope="module")
def two_hosts(tmp_path_factory):
    """The server; the single-host run under way (it needs no worker) and the two-host run importing;
    the deployment and two workers polling the pool. Yields the server, the root and the processes."""
    root = tmp_path_factory.mktemp("hosts")
    with running_server(root / "server") as server, contextlib.ExitStack() as stack:
        procs = {
            "single": _pipeline(server, root, "single", _settings(root / "single")),
            "parent": _pipeline(server, root, "parent", _settings(
                root / "parent",
                orchestration={"shard_deployment": DEPLOYMENT, "retries": 0},
                storage={"shared_url": str(root / "shared")},
            )),
        }  # fmt: skip
        (root / "single.go").touch()
        stack.callback(_kill, procs)
        for h in HOSTS:
            env = _worker_env(_host_config(root, h))
            stack.enter_context(running_worker(server, POOL, root / h / "cwd", h, env=env))
        _register(server)
        with server.client() as client:

            def polling() -> bool:
                found = client.post(f"/work_pools/{POOL}/workers/filter", json={}).json()
                return {w["name"] for w in found} >= set(HOSTS)

            wait_for(polling, 90, "both workers to poll the pool")
        yield server, root, procs


def _kill(procs: dict[str, subprocess.Popen]) -> None:
    for proc in procs.values():
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_one_pipeline_on_two_hosts_matches_a_single_host_run(two_hosts):
    server, root, procs = two_hosts
    shared, parent_dir, single_dir = root / "shared", root / "parent", root / "single"
    started = time.monotonic()
    (root / "parent.go").touch()
    for name, proc in procs.items():
        _finish(proc, root / f"{name}.log", max(10.0, 240 - (time.monotonic() - started)))

    with server.client() as client:
        runs = client.post("/flow_runs/filter", json={"flows": {"name": {"any_": ["shard"]}}}).json()
        task_runs = client.post("/task_runs/filter", json={"task_runs": {"name": {"like_": ":"}}}).json()
    # Every device shard ran as a flow run of the deployment, on one of the hosts, tagged with it.
    assert len(runs) == 2 * len(APPS) and all(r["state_type"] == "COMPLETED" for r in runs)
    by_host = {h: [r["name"] for r in runs if f"host:{h}" in r["tags"]] for h in HOSTS}
    assert all(by_host.values()), by_host
    assert sum(map(len, by_host.values())) == len(runs)
    assert {r["name"] for r in runs} == {
        f"r1-{stage}-{app}" for stage in ("explore", "rollout.error_intervention") for app in APPS
    }
    assert all({"run:r1", f"app:{r['name'].rsplit('-', 1)[1]}"} <= set(r["tags"]) for r in runs)
    # The parent's task runs keep their names: explore:<pkg>, rollout:<pkg>.
    names = {t["name"] for t in task_runs}
    assert {f"{s}:{a}" for s in ("explore", "rollout") for a in APPS} <= names

    with Store(parent_dir) as store, Store(single_dir) as alone:
        shards = RunRepo(store).shards("r1")
        assert shards and all(s.status == "done" for s in shards), [
            (s.stage, s.app, s.last_error) for s in shards
        ]
        records = ingested(store, "r1")
        assert len(records) == 2 * len(APPS) and {r["host"] for r in records} == set(HOSTS)
        assert all(r["status"] == "done" for r in records)
        assert RunRepo(alone).shards("r1") and all(s.status == "done" for s in RunRepo(alone).shards("r1"))
        counts = _counts(store)
        assert counts == _counts(alone) and all(counts.values()), (counts, _counts(alone))
        for table in ("sessions", "observations", "trajectories", "steps"):
            assert _ids(store, table) == _ids(alone, table), table
        # Every referenced screenshot arrived in the parent's blob store.
        shas = (
            store.cursor()
            .execute("SELECT screenshot_sha FROM observations UNION SELECT screenshot_sha FROM steps")
            .fetchall()
        )
        assert shas and all(store.blobs.exists(s) for (s,) in shas)

        # Re-ingesting every manifest adds nothing: marked ones are skipped, and even unmarked the rows are the same.
        storage = SharedStorage(str(shared))
        folders = [m.rsplit("/", 1)[0] for m in storage.glob("r1/*/*/manifest.json")]
        assert len(folders) == 2 * len(APPS)
        before = store.table_counts()
        for folder in folders:
            stage = json.loads(storage.read_bytes(f"{folder}/manifest.json"))["stage"]
            allowed = OUTPUT_TABLES[stage_family(stage)]
            assert ingest_shard_files(store, storage, folder, allowed=allowed).already
            assert ingest_shard_files(store, storage, folder, allowed=allowed, mark=False).rows_added == 0
        assert store.table_counts() == before
    print(f"two hosts: {by_host}; wall {time.monotonic() - started:.0f}s", file=sys.stderr)


def test_a_failed_shard_leaves_its_error_and_its_host_in_the_manifest(two_hosts, tmp_path, monkeypatch):
    """The shard flow on a host whose phone cannot start the app: the flow run fails with the device's
    error, and its manifest (written all the same) says failed, why, whether to retry, and where."""

    from flows.shard import shard_flow
    from openmobile_core.errors import DeviceError
    from openmobile_core.store.runs import shard_id
    from openmobile_core.store.shard_files import (
        Manifest,
        explore_inputs,
        read_manifest,
        shard_folder,
        write_shard_files,
    )
    from tasks.remote import _failure
    from tasks.runtime import close_all

    server = two_hosts[0]
    app, sid = APPS[0], shard_id("r2", "explore", APPS[0])
    config = tmp_path / "host-c.yaml"
    host = {"data_dir": str(tmp_path / "host-c"), "devices": {"spec": "sim:1", "sim": {"broken_apps": [app]}},
            "orchestration": {"host": "host-c"}}  # fmt: skip
    config.write_text(yaml.safe_dump(host))
    monkeypatch.setenv("OPENMOBILE_CONFIG", str(config))
    storage, folder = SharedStorage(str(tmp_path / "shared")), shard_folder("r2", sid, 1)
    parent = _settings(tmp_path / "parent").with_overrides(
        {"explore.sessions_per_app": 1, "explore.steps": 2}
    )
    with Store(parent.data_dir) as store:
        header = Manifest(
            "r2", "explore", sid, app, 1, host="", kind="input", status="done", tables={}, blobs={}
        )
        write_shard_files(store, storage, f"{folder}/input", explore_inputs("r2", app, sid), header)
    try:
        with (
            api_of(server),
            pytest.raises(DeviceError, match="does not start"),
        ):
            shard_flow(run="r2", stage="explore", name=app, shard_id=sid, folder=folder, params={"sessions": 1},
                       config=parent.model_dump(mode="json"), shared_url=storage.url)  # fmt: skip
    finally:
        close_all()
    manifest, _ = read_manifest(storage, folder)
    assert (manifest.status, manifest.host, manifest.rows["sessions"]) == ("failed", "host-c", 0)
    assert manifest.error["type"] == "DeviceError" and manifest.error["transient"] is False
    error = _failure("r2-explore-x", None, manifest, storage.url_of(folder))
    assert "on host-c" in str(error) and "does not start" in str(error) and not error.transient
    assert not list((tmp_path / "host-c" / "scratch").iterdir())  # the scratch store is gone
