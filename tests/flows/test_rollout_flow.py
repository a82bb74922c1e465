"""The rollout flow and CLI on a real temporary Prefect server, after a small explore → memory →
synthesize run with the offline backend: shards per app slice, the skip-done rule, a failed shard
rerun to the same rows, the `rollout` and `trajectories` commands and their clean errors."""

from __future__ import annotations

import asyncio
import json
import shutil

import pytest
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import Settings
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from tasks.runtime import close_all, store_for

pytestmark = [pytest.mark.prefect, pytest.mark.slow]

APPS = ["com.google.android.contacts", "com.google.android.deskclock"]


@pytest.fixture(scope="module")
def synthesized(tmp_path_factory, prefect_server):
    from flows.explore import explore_flow
    from flows.memory import memory_flow
    from flows.synthesize import synthesize_flow

    data_dir = tmp_path_factory.mktemp("rollout") / "data"
    settings = Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "devices": {"spec": "sim:2"},
            "orchestration": {"retries": 0, "retry_delay": 0},
        }
    )
    config = settings.model_dump(mode="json")
    assert not explore_flow(run="t1", apps=APPS, sessions_per_app=3, steps=8, config=config)["failed"]
    assert not memory_flow(run="t1", config=config)["failed"]
    assert not synthesize_flow(run="t1", config=config)["failed"]
    accepted = TaskRepo(store_for(data_dir)).tasks("t1", status="accepted")
    assert {t.app for t in accepted} == set(APPS) and all(
        len([t for t in accepted if t.app == a]) >= 2 for a in APPS
    )
    close_all()
    yield settings
    close_all()


def _copy(synthesized, tmp_path):
    close_all()
    data_dir = tmp_path / "data"
    shutil.copytree(synthesized.data_dir, data_dir)
    return data_dir


def _config(data_dir, **extra) -> dict:
    base = {
        "data_dir": str(data_dir),
        "devices": {"spec": "sim:2"},
        "orchestration": {"retries": 0, "retry_delay": 0},
        "rollout": {"tasks_per_shard": 1},
    }
    base.update(extra)
    return Settings.model_validate(base).model_dump(mode="json")


def _cli(tmp_path, data_dir, name: str = "openmobile.yaml", devices: str = ""):
    config = tmp_path / name
    config.write_text(
        f"orchestration:\n  retries: 0\n  retry_delay: 0\nrollout:\n  tasks_per_shard: 1\n{devices}"
    )
    runner = CliRunner()
    base = ["--config", str(config), "--data-dir", str(data_dir)]
    return lambda *args: runner.invoke(app, [*base, *args])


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


def _artifact(key: str) -> list[dict]:
    """The latest table artifact under ``key``, as rows."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterKey

    async def fetch():
        async with get_client() as client:
            return await client.read_artifacts(
                artifact_filter=ArtifactFilter(key=ArtifactFilterKey(any_=[key]))
            )

    found = sorted(asyncio.run(fetch()), key=lambda a: a.created)
    assert found, f"no artifact {key}"
    data = found[-1].data
    return json.loads(data) if isinstance(data, str) else data


def _rows(data_dir, run: str = "t1") -> list[tuple]:
    """Every trajectory of ``run`` with its steps, as comparable tuples."""
    repo = TrajectoryRepo(store_for(data_dir))
    out = []
    for t in repo.trajectories(run):
        steps = tuple(
            (s.id, s.actor, s.action.to_json(), s.intervention, s.distance) for s in repo.steps(t.id)
        )
        out.append((t.id, t.task_id, t.strategy, t.status, t.steps, t.success, t.verified_success, steps))
    return out


@pytest.fixture(scope="module")
def rolled(synthesized, tmp_path_factory):
    """An uninterrupted rollout (expert, 2 tasks per app, one task per shard): the reference rows."""
    from flows.rollout import rollout_flow

    data_dir = _copy(synthesized, tmp_path_factory.mktemp("rolled"))
    state = rollout_flow(run="t1", strategy="expert", limit=2, config=_config(data_dir), return_state=True)
    summary = state.result()
    rows = _rows(data_dir)
    counts = store_for(data_dir).table_counts()
    close_all()
    return data_dir, state, summary, rows, counts


def test_one_shard_per_app_slice_and_a_second_call_skips_them(rolled):
    from flows.rollout import rollout_flow

    data_dir, state, summary, rows, counts = rolled
    names = sorted(f"{a}:{k}" for a in APPS for k in (0, 1))
    assert sorted(summary["done"]) == names and not summary["failed"], summary
    assert summary["stage"] == "rollout.expert" and len(summary["task_ids"]) == 4
    runs = _task_runs(str(state.state_details.flow_run_id))
    assert sorted(r.name for r in runs if r.name.startswith("rollout:")) == [f"rollout:{n}" for n in names]
    store = store_for(data_dir)
    shards = RunRepo(store).shards(run_id="t1", stage="rollout.expert")
    assert sorted((s.app, s.slice) for s in shards) == sorted((a, str(k)) for a in APPS for k in (0, 1))
    assert {s.status for s in shards} == {"done"}
    assert all(len(s.params["task_ids"]) == 1 and s.params["strategy"] == "expert" for s in shards)
    assert sorted(t for s in shards for t in s.params["task_ids"]) == sorted(summary["task_ids"])
    assert {r[1] for r in rows} == set(summary["task_ids"]) and len(rows) == 4
    # Every trajectory is verified against the goal checks on the simulated phone, and has steps.
    assert all(r[6] is not None and r[7] for r in rows), rows
    assert {row["strategy"] for row in summary["table"]} == {"expert"}
    shard_rows = _artifact("rollout-expert-t1-apps")
    assert sorted(r["shard"] for r in shard_rows) == names
    assert all(r["trajectories"] == 1 and r["status"] == "done" and r["steps/traj"] for r in shard_rows)
    [strategy_row] = _artifact("rollout-t1-strategies")
    assert strategy_row["strategy"] == "expert" and strategy_row["trajectories"] == 4
    again = rollout_flow(run="t1", strategy="expert", limit=2, config=_config(data_dir))
    assert sorted(again["skipped"]) == names and not again["done"] and not again["failed"]
    assert store_for(data_dir).table_counts() == counts
    close_all()


def test_a_failed_shard_is_recorded_and_rerun_completes_it_with_the_same_rows(rolled, synthesized, tmp_path):
    reference = rolled[3]
    data_dir = _copy(synthesized, tmp_path)
    # A planted failure: every device call disconnects, so each episode fails all its plays.
    broken = _cli(tmp_path, data_dir, "broken.yaml", devices="devices:\n  sim:\n    disconnect_rate: 1.0\n")
    result = broken("rollout", "--run", "t1", "--strategy", "expert", "--limit", "2")
    assert result.exit_code == 1 and "rerun --failed" in result.output, result.output
    close_all()
    store = store_for(data_dir)
    shards = RunRepo(store).shards(run_id="t1", stage="rollout.expert")
    assert len(shards) == 4 and {s.status for s in shards} == {"failed"}
    assert all("Disconnected" in (s.last_error or "") for s in shards), [s.last_error for s in shards]
    assert TrajectoryRepo(store).trajectories("t1") == []
    close_all()
    healthy = _cli(tmp_path, data_dir)
    result = healthy("rerun", "--failed", "--run", "t1", "--stage", "rollout")
    assert result.exit_code == 0, result.output
    assert "re-submitting 4 failed rollout.expert shard(s)" in result.output
    store = store_for(data_dir)
    assert {s.status for s in RunRepo(store).shards(run_id="t1", stage="rollout.expert")} == {"done"}
    assert _rows(data_dir) == reference
    close_all()
    # Nothing is left to rerun, and a second rerun writes nothing.
    counts = store_for(data_dir).table_counts()
    close_all()
    result = healthy("rerun", "--failed", "--run", "t1")
    assert result.exit_code == 0 and "no failed shards" in result.output
    assert store_for(data_dir).table_counts() == counts
    close_all()


def test_rollout_and_trajectories_commands(synthesized, tmp_path):
    data_dir = _copy(synthesized, tmp_path)
    cli = _cli(tmp_path, data_dir)
    result = cli(
        "rollout", "--run", "t1", "--strategy", "error_intervention", "--apps", APPS[0], "--limit", "2"
    )
    assert result.exit_code == 0, result.output
    assert "strategies of run t1 over the 2 task(s) just rolled out" in result.output
    assert "error_intervention" in result.output
    close_all()
    result = cli("trajectories", "--run", "t1", "--json")
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output)
    assert len(rows) == 2 and {r["app"] for r in rows} == {APPS[0]}
    assert {r["strategy"] for r in rows} == {"error_intervention"}
    assert all(r["verified_success"] is not None and r["success_source"] for r in rows)
    result = cli("trajectories", "--run", "t1", "--strategy", "expert", "--json")
    assert result.exit_code == 0 and json.loads(result.output) == []
    result = cli("trajectories", "--run", "t1")
    assert result.exit_code == 0 and "2 trajectory(ies) of run t1" in result.output
    assert rows[0]["id"] in result.output
    result = cli("trajectories", "show", rows[0]["id"], "--json")
    assert result.exit_code == 0, result.output
    shown = json.loads(result.output)
    steps = shown["step_records"]
    assert len(steps) == shown["steps"] and [s["index"] for s in steps] == list(range(len(steps)))
    assert steps[0]["actor"] == "learner"  # error intervention: the learner starts
    # The monitor judges every learner step after the first.
    assert all(s["monitor"] is not None for s in steps[1:] if s["actor"] == "learner")
    assert sum(s["intervention"] for s in steps) == shown["interventions"]
    assert sum(s["error_recovery"] for s in steps) == shown["error_recoveries"]
    result = cli("trajectories", "show", rows[0]["id"])
    assert result.exit_code == 0 and "verified by checks" in result.output and "monitor" in result.output
    close_all()


def test_bad_input_exits_2_and_writes_nothing(synthesized, tmp_path):
    data_dir = _copy(synthesized, tmp_path)
    cli = _cli(tmp_path, data_dir)
    counts = store_for(data_dir).table_counts()
    RunRepo(store_for(data_dir)).ensure_run("empty", {}, 0)
    close_all()
    for args, message in (
        (("rollout", "--run", "nope"), "no run"),
        (("rollout", "--run", "empty"), "no accepted tasks"),
        (("rollout", "--run", "t1", "--apps", "com.example.none"), "no accepted tasks in run"),
        (("rollout", "--run", "t1", "--strategy", "magic"), "magic"),
        (("rollout", "--run", "t1", "--strategy", "expert", "--round", "1"), "only self_evolution"),
        (("rollout", "--run", "t1", "--devices", "adb:emulator-5554"), "needs a model for"),
        (("rerun", "--failed", "--run", "t1", "--stage", "nowhere"), "unknown stage"),
        (("trajectories", "show", "traj_nope"), "no trajectory"),
    ):
        result = cli(*args)
        assert result.exit_code == 2 and message in result.output, (args, result.output)
        close_all()
    store = store_for(data_dir)
    after = store.table_counts()
    assert after.get("trajectories", 0) == 0 and after.get("steps", 0) == 0
    assert not [s for s in RunRepo(store).shards() if s.stage.startswith("rollout")]
    assert {k: v for k, v in after.items() if k != "runs"} == {k: v for k, v in counts.items() if k != "runs"}
    close_all()
