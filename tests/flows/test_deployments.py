"""Deployments, schedules and the three ways to rerun failed shards, against ONE real
``prefect server start`` on loopback and a real ``prefect worker start --type process``.

One story, in order, so that every flow run serves a case (the worker runs one flow run at a time:
they share the host's DuckDB file):
  (e) ``openmobile deploy`` registers every deployment of deploy/prefect.yaml with its stable name,
      tags and pool, and the limits; a second deploy updates in place and keeps a switched-on schedule;
  (a) a deployment with a short interval schedule produces a scheduled run that the worker
      (started with ``openmobile worker``) completes;
  then a pipeline run ``p`` in which three broken apps fail their explore shards ends Failed (the
  other app's shard done), the host config is fixed, and the failed shards are rerun one per way:
  (d) ``openmobile rerun --failed --apps`` the first, (c) the ``rerun-failed`` deployment run with
  parameters the second, (b) the UI's "Retry" of the failed pipeline run (the same API call) the
  last: the run ends Completed; each time only the shards asked for ran, no row was duplicated.
"""

from __future__ import annotations

import subprocess
import sys
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest
import yaml

from flows.deployments import DEFAULT_FILE, load_specs, register, retry_flow_run
from flows.rerun import plan_rerun
from openmobile_core.config import load_config
from openmobile_core.errors import ConfigError, StoreError
from openmobile_core.store import Store
from openmobile_core.store.runs import RunRepo
from tasks.runtime import close_all
from tests.fakes.prefect_server import SCHEDULER_SETTINGS, api_of, running_server, running_worker, wait_for

pytestmark = [pytest.mark.prefect, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]
OK = "com.android.settings"
B1, B2, B3 = "com.google.android.deskclock", "com.google.android.contacts", "org.tasks"
POOL = "openmobile"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    home = tmp_path_factory.mktemp("prefect")
    with running_server(home, env=SCHEDULER_SETTINGS) as srv:
        yield srv


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    """This host's openmobile.yaml (absolute data_dir), read by every deployed flow run."""
    root = tmp_path_factory.mktemp("host")
    _write_host_config(root, broken=[B1, B2, B3])
    return root


def _write_host_config(root: Path, broken: list[str]) -> None:
    config = {
        "data_dir": str(root / "data"),
        "devices": {"spec": "sim:2", "sim": {"broken_apps": broken}},
        "explore": {"sessions_per_app": 1, "steps": 3},
        "orchestration": {"retries": 0, "retry_delay": 0, "host": "lab-1"},
    }
    (root / "openmobile.yaml").write_text(yaml.safe_dump(config))


def _cli(server, host: Path, *args: str, config: Path | None = None) -> subprocess.CompletedProcess:
    env = server.env(PYTHONPATH=str(ROOT), OPENMOBILE_CONFIG=str(config or host / "openmobile.yaml"))
    return subprocess.run(
        [sys.executable, "-m", "openmobile_cli.main", *args],
        cwd=host, env=env, capture_output=True, text=True, timeout=180,
    )  # fmt: skip


def _post(server, path: str, body: dict) -> list | dict:
    with server.client() as client:
        response = client.post(path, json=body)
        response.raise_for_status()
        return response.json()


def _deployments(server) -> dict[str, dict]:
    rows = _post(server, "/deployments/filter", {})
    flows = {f["id"]: f["name"] for f in _post(server, "/flows/filter", {})}
    return {f"{flows[d['flow_id']]}/{d['name']}": d for d in rows}


def _flow_run(server, flow_run_id: str) -> dict:
    with server.client() as client:
        return client.get(f"/flow_runs/{flow_run_id}").json()


def _final(server, flow_run_id: str, timeout: float = 150, after: int = 0) -> dict:
    """The flow run once it is in a final state, on a run count above ``after``."""

    def done():
        run = _flow_run(server, flow_run_id)
        state = run.get("state") or {}
        final = state.get("type") in ("COMPLETED", "FAILED", "CRASHED", "CANCELLED")
        return run if final and run["run_count"] > after else None

    return wait_for(done, timeout, f"flow run {flow_run_id} to finish", every=0.5)


def _run_deployment(server, full_name: str, parameters: dict) -> str:
    deployment_id = _deployments(server)[full_name]["id"]
    run = _post(server, f"/deployments/{deployment_id}/create_flow_run", {"parameters": parameters})
    return run["id"]


def _open(host: Path) -> Store:
    """The host's store, opened once the flow run's process has let go of it (one writer per file)."""

    def attempt():
        try:
            return Store(host / "data")
        except StoreError:
            return None

    return wait_for(attempt, 30, "the flow run's process to release the DuckDB file", every=0.2)


def _shards(host: Path, run: str) -> dict[tuple[str, str], tuple[str, int]]:
    """(stage, app) → (status, attempts); the store is opened and closed at once."""
    with _open(host) as store:
        return {(s.stage, s.app): (s.status, s.attempts) for s in RunRepo(store).shards(run_id=run)}


def _sessions(host: Path, run: str) -> dict[str, int]:
    with _open(host) as store:
        rows = (
            store.cursor()
            .execute("SELECT app, count(*) FROM sessions WHERE run_id = ? GROUP BY app", [run])
            .fetchall()
        )
    return dict(rows)


def _explored(host: Path, run: str) -> dict[str, tuple[str, int]]:
    return {app: v for (stage, app), v in _shards(host, run).items() if stage == "explore"}


def _new_task_runs(server, run: str, before: list[str], expected: list[str]) -> list[str]:
    """Check that exactly ``expected`` shard task runs were added since ``before``; the new list."""
    now = _task_run_names(server, run)
    added = list(now)
    for name in before:
        added.remove(name)
    assert sorted(added) == sorted(expected), (added, expected)
    return now


def _task_run_names(server, run: str) -> list[str]:
    """The shard task runs (``<stage>:<package>``) of ``run`` over all its flow runs."""
    rows = _post(server, "/task_runs/filter", {"task_runs": {"tags": {"all_": [f"run:{run}"]}}})
    return sorted(r["name"] for r in rows if r["name"].startswith(("explore:", "memory:")))


def test_deploy_schedule_retry_and_rerun_failed(server, host, tmp_path):
    started = time.monotonic()

    def mark(what: str) -> None:  # where the time goes, in the -s output
        print(f"{time.monotonic() - started:6.1f}s {what}")

    # (e) openmobile deploy: every deployment of the file, stable names and tags, pools and limits.
    deploy_config = tmp_path / "deploy.yaml"
    deploy_config.write_text(
        yaml.safe_dump(
            {
                "devices": {"spec": "sim:2"},
                "orchestration": {"host": "lab-1"},
                "models": {"judge": {"model": "openai/fake-judge", "api_base": "http://127.0.0.1:9/v1", "max_concurrency": 3}},
            }
        )
    )  # fmt: skip
    mark("deploy")
    first = _cli(server, host, "deploy", config=deploy_config)
    assert first.returncode == 0, first.stdout + first.stderr
    specs = load_specs(DEFAULT_FILE)
    expected = {
        "pipeline/openmobile-pipeline", "explore/openmobile-explore", "memory/openmobile-memory",
        "synthesize/openmobile-synthesize", "rollout/openmobile-rollout", "export/openmobile-export",
        "rerun/rerun-failed", "shard/openmobile-shard",
    }  # fmt: skip
    deployed = _deployments(server)
    assert set(deployed) == expected == {s.full_name for s in specs}
    for spec in specs:
        d = deployed[spec.full_name]
        stage = spec.full_name.split("/")[0]
        assert d["work_pool_name"] == spec.work_pool and "openmobile" in d["tags"], d
        assert spec.work_pool == (POOL if stage != "shard" else "openmobile-devices")
        assert f"stage:{stage}" in d["tags"] or stage == "rerun"
        assert d["entrypoint"] == spec.module_entrypoint  # MODULE entrypoint: any host's venv runs it
    nightly = deployed["explore/openmobile-explore"]["schedules"]
    assert [(s["slug"], s["active"], s["schedule"]["cron"]) for s in nightly] == [
        ("nightly-explore", False, "0 2 * * *")
    ]  # example schedules ship paused
    limits = {row["name"]: row["limit"] for row in _post(server, "/v2/concurrency_limits/filter", {})}
    assert limits["devices-lab-1-sim-2"] == 2
    assert limits["model-openai-fake-judge-http-127-0-0-1-9-v1"] == 3

    # An operator switches the nightly schedule on in the UI; the second deploy runs later (below).
    with server.client() as client:
        pipeline_id = deployed["explore/openmobile-explore"]["id"]
        client.patch(
            f"/deployments/{pipeline_id}/schedules/{nightly[0]['id']}", json={"active": True}
        ).raise_for_status()

    mark("(a)")
    # (a) a deployment with a short interval schedule, from a prefect.yaml of its own (the loader is
    # generic over the file's entries), registered in-process; its first run is due in a few seconds,
    # the next a minute later.
    anchor = (datetime.now(UTC) - timedelta(seconds=55)).isoformat()
    sched_file = tmp_path / "prefect.yaml"
    sched_file.write_text(
        yaml.safe_dump(
            {
                "deployments": [
                    {
                        "name": "every-minute",
                        "entrypoint": "flows/explore.py:explore_flow",
                        "tags": ["openmobile", "stage:explore"],
                        "work_pool": {"name": POOL},
                        "parameters": {"run": "s", "apps": [OK]},
                        "schedules": [
                            {"interval": 60, "anchor_date": anchor, "slug": "minutely", "active": True}
                        ],
                    }
                ]
            }
        )
    )
    with api_of(server):
        (sched,) = register(load_specs(sched_file))
    assert sched.full_name == "explore/every-minute" and sched.work_pool == POOL
    sched_id = str(sched.id)

    # The worker: `openmobile worker` creates this host's device limit, then becomes the Prefect worker.
    with server.client() as client:
        client.delete("/v2/concurrency_limits/devices-lab-1-sim-2").raise_for_status()
    worker_env = {"PYTHONPATH": str(ROOT), "OPENMOBILE_CONFIG": str(host / "openmobile.yaml")}
    command = [sys.executable, "-m", "openmobile_cli.main", "worker", "--pool", POOL, "--name", "lab-1"]
    with running_worker(server, POOL, host / "work", "lab-1", env=worker_env, command=command) as worker_log:

        def scheduled_run():
            body = {"flow_runs": {"deployment_id": {"any_": [sched_id]}}}
            runs = [r for r in _post(server, "/flow_runs/filter", body) if r["state_type"] == "COMPLETED"]
            return runs[0] if runs else None

        try:
            ran = wait_for(scheduled_run, 120, "the scheduled run to complete", every=0.5)
        except AssertionError:
            raise AssertionError(worker_log.read_text()[-4000:]) from None
        assert ran["auto_scheduled"] and ran["name"] == "s-explore"
        log = worker_log.read_text()
        assert "device limit devices-lab-1-sim-2 (2 slots)" in log and "--limit 1" in log, log[:2000]
        limits = {row["name"]: row["limit"] for row in _post(server, "/v2/concurrency_limits/filter", {})}
        assert limits["devices-lab-1-sim-2"] == 2
        with server.client() as client:  # no more scheduled runs: the story goes on
            client.delete(f"/deployments/{sched_id}").raise_for_status()
        assert _shards(host, "s") == {("explore", OK): ("done", 1)}

        mark("(b) run")
        # A pipeline run whose explore shards of B1, B2, B3 fail: OK's goes on, the run ends Failed.
        pipeline = {
            "params": {
                "run": "p",
                "apps": [OK, B1, B2, B3],
                # explore only: each later stage would add ~20 s per flow run (the embedding model
                # loads in every run's process); they skip done shards the same way
                "stages": {
                    "memory": False,
                    "synthesize": False,
                    "rollout": False,
                    "export": False,
                    "analyze": False,
                },
            }
        }
        p_id = _run_deployment(server, "pipeline/openmobile-pipeline", pipeline)
        again = _cli(server, host, "deploy", config=deploy_config)  # (e) twice, while the worker runs
        assert again.returncode == 0, again.stdout + again.stderr
        failed = _final(server, p_id)
        assert failed["state_type"] == "FAILED", worker_log.read_text()[-4000:]
        assert failed["name"] == "p-pipeline" and "PipelineFailed" in failed["state"]["message"]
        explore = {app: ("failed", 1) for app in (B1, B2, B3)} | {OK: ("done", 1)}
        assert _explored(host, "p") == explore
        assert _sessions(host, "p") == {OK: 1}
        tasks = _task_run_names(server, "p")

        redeployed = _deployments(server)
        assert set(redeployed) == expected  # updated in place: no second copy of any deployment
        assert all(redeployed[n]["id"] == deployed[n]["id"] for n in expected)
        assert [s["active"] for s in redeployed["explore/openmobile-explore"]["schedules"]] == [True]

        # The operator fixes the host, then reruns the failed shards.
        _write_host_config(host, broken=[])

        mark("(d)")
        # (d) openmobile rerun --failed --apps (the CLI runs the flow in its own process; the worker
        # is idle, so the DuckDB file has one writer).
        with pytest.raises(ConfigError, match="no shard of app"):  # checked before anything runs
            plan_rerun(load_config(host / "openmobile.yaml", {}, env={}), "p", apps=["com.example.nope"])
        close_all()
        cli = _cli(server, host, "rerun", "--failed", "--run", "p", "--apps", B1)
        assert cli.returncode == 0, cli.stdout + cli.stderr
        explore[B1] = ("done", 2)
        assert _explored(host, "p") == explore
        tasks = _new_task_runs(server, "p", tasks, [f"explore:{B1}"])

        mark("(c)")
        # (c) the rerun-failed deployment, "Run" with parameters: only B2.
        c_id = _run_deployment(
            server, "rerun/rerun-failed", {"run": "p", "apps": [B2], "stages": ["explore"]}
        )
        rerun = _final(server, c_id)
        assert rerun["state_type"] == "COMPLETED", worker_log.read_text()[-4000:]
        explore[B2] = ("done", 2)
        assert _explored(host, "p") == explore
        tasks = _new_task_runs(server, "p", tasks, [f"explore:{B2}"])

        mark("(b) retry")
        # (b) the UI's "Retry" of the failed pipeline run — the very call the UI makes: only B3 is left.
        with api_of(server):
            retry_flow_run(p_id)
        retried = _final(server, p_id, after=failed["run_count"])
        assert retried["state_type"] == "COMPLETED", worker_log.read_text()[-4000:]
        assert retried["name"] == "p-pipeline"  # the same flow run, the same run id
        explore[B3] = ("done", 2)
        assert _explored(host, "p") == explore
        _new_task_runs(server, "p", tasks, [f"explore:{B3}"])
        assert _sessions(host, "p") == dict.fromkeys((OK, B1, B2, B3), 1)  # no row duplicated
    print(f"deployments story: {time.monotonic() - started:.0f}s after the server started")


def test_model_requests_hold_their_endpoint_limit_on_the_server(server, tmp_path):
    """``client_for`` with ``orchestration.global_concurrency`` holds a ``model-<slug>`` slot during
    each real request (seen from inside the request), strictly: a missing limit is a ConfigError."""
    from openmobile_core.config import Settings
    from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
    from openmobile_core.llm.slots import model_limit_name
    from tasks.runtime import client_for
    from tests.fakes.llm import fake_models, scores_reply
    from tests.fakes.openai_server import FakeOpenAIServer

    seen: list[int] = []

    def reply(request):
        with server.client() as client:  # the limit as the server sees it while the request is in flight
            seen.append(client.get(f"/v2/concurrency_limits/{name}").json()["active_slots"])
        return scores_reply(request)

    with FakeOpenAIServer(reply) as llm, api_of(server):
        models = fake_models(llm.base_url, max_retries=0)
        name = model_limit_name(models.judge.model, models.judge.api_base)
        settings = Settings.model_validate(
            {
                "data_dir": str(tmp_path / "data"),
                "models": models.model_dump(),
                "orchestration": {"global_concurrency": True},
            }
        )
        task = ScoringInput(app_name="Clock", task="Set an alarm for 7:00 AM")
        try:
            with pytest.raises(ConfigError, match=f"limit '{name}' is missing"):
                client_for(settings).run(TASK_SCORING, task)
            assert llm.requests == []  # no slot, no request
            _post(server, "/v2/concurrency_limits/", {"name": name, "limit": 2})
            client_for(settings).run(TASK_SCORING, task)
        finally:
            close_all()
    assert seen == [1]
    with server.client() as client:
        assert client.get(f"/v2/concurrency_limits/{name}").json()["active_slots"] == 0
