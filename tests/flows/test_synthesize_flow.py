"""The synthesize flow and CLI on a real temporary Prefect server, after a small explore + memory run;
the generator is a model behind the fake OpenAI-compatible server (litellm's real path)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from openmobile_cli.commands_run import ROLLOUT_LIMIT
from openmobile_cli.main import app
from openmobile_core.config import Settings
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from tasks.runtime import close_all, store_for
from tests.fakes.openai_server import FakeOpenAIServer
from tests.unit.synthesis_helpers import tasks_reply

pytestmark = [pytest.mark.prefect, pytest.mark.slow]

APPS = ["com.google.android.contacts", "com.google.android.deskclock"]


@pytest.fixture(scope="module")
def remembered(tmp_path_factory, prefect_server):
    from flows.explore import explore_flow
    from flows.memory import memory_flow

    data_dir = tmp_path_factory.mktemp("synthesize") / "data"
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
    close_all()
    yield settings
    close_all()


def _cli(tmp_path, data_dir, server):
    config = tmp_path / "openmobile.yaml"
    config.write_text(
        "models:\n  generator:\n    model: openai/fake-vlm\n"
        f"    api_base: {server.base_url}\n    max_retries: 1\n    reasks: 1\n"
        "orchestration:\n  retries: 0\n  retry_delay: 0\n"
    )
    runner = CliRunner()
    base = ["--config", str(config), "--data-dir", str(data_dir)]
    return lambda *args: runner.invoke(app, [*base, *args])


def _copy(remembered, tmp_path):
    import shutil

    close_all()
    data_dir = tmp_path / "data"
    shutil.copytree(remembered.data_dir, data_dir)
    return data_dir


def test_synthesize_cli_twice_then_a_failure_redone_by_rerun(remembered, tmp_path):
    data_dir = _copy(remembered, tmp_path)
    with FakeOpenAIServer(tasks_reply) as server:
        cli = _cli(tmp_path, data_dir, server)
        result = cli("synthesize", "--run", "t1", "--max-screens", "3")
        assert result.exit_code == 0, result.output
        assert len(server.requests) == 6  # 3 sources × 2 apps, judge and goals offline
        assert "accepted per app, with two examples" in result.output
        store = store_for(data_dir)
        counts, tasks = store.table_counts(), TaskRepo(store).tasks("t1")
        assert {t.app for t in tasks} == set(APPS) and all(
            t.producer.model == "openai/fake-vlm" for t in tasks
        )
        close_all()
        server.reset_log()
        result = cli("synthesize", "--run", "t1", "--max-screens", "3")
        assert result.exit_code == 0, result.output
        assert server.requests == [] and store_for(data_dir).table_counts() == counts
        close_all()
        # A larger budget on a generator that now answers prose: the new sources fail, the shard too.
        server.responder = lambda r: "I would suggest exploring the settings."
        result = cli("synthesize", "--run", "t1", "--max-screens", "4", "--apps", APPS[0])
        assert result.exit_code == 1 and "rerun --failed" in result.output
        assert len(server.requests) == 2  # one new source: asked and re-asked
        store = store_for(data_dir)
        [shard] = [s for s in RunRepo(store).shards("t1") if s.stage == "synthesize" and s.status == "failed"]
        assert shard.app == APPS[0] and "ModelOutputError" in shard.last_error
        close_all()
        server.responder = tasks_reply
        server.reset_log()
        result = cli("rerun", "--failed", "--run", "t1")
        assert result.exit_code == 0, result.output
        assert len(server.requests) == 1  # only the failed source
        store = store_for(data_dir)
        sources = TaskRepo(store).sources("t1", APPS[0], "memory")
        assert len(sources) == 4 and {s.status for s in sources.values()} == {"done"}
    close_all()


def test_strategies_land_in_one_table_and_tasks_compares_them(remembered, tmp_path):
    data_dir = _copy(remembered, tmp_path)
    with FakeOpenAIServer(tasks_reply) as server:
        cli = _cli(tmp_path, data_dir, server)
        for strategy in ("memory", "coupled", "reverse"):
            result = cli(
                "synthesize", "--run", "t1", "--apps", APPS[0], "--strategy", strategy, "--max-screens", "2"
            )
            assert result.exit_code == 0, (strategy, result.output)
            close_all()
        result = cli("tasks", "--run", "t1", "--json")
        assert result.exit_code == 0, result.output
        rows = json.loads(result.output)
        assert {r["strategy"] for r in rows} == {"memory", "coupled", "reverse"}
        assert {r["status"] for r in rows} <= {"accepted", "filtered"}
        assert all(r["status"] == "accepted" or r["reason"] for r in rows)
        result = cli("tasks", "--run", "t1")
        assert result.exit_code == 0 and "strategies of run t1" in result.output
        for strategy in ("memory", "coupled", "reverse"):
            assert strategy in result.output
        lines = cli("tasks", "--run", "t1", "--strategy", "coupled", "--jsonl").output.strip().splitlines()
        assert lines and all(json.loads(line)["strategy"] == "coupled" for line in lines)
        task = next(r for r in rows if r["strategy"] == "memory")
        result = cli("tasks", "show", task["id"], "--json")
        assert result.exit_code == 0, result.output
        shown = json.loads(result.output)
        assert shown["instruction"] == task["instruction"] and shown["goal"]["status"] in (
            "valid",
            "unverifiable",
            "invalid",
        )
        assert [c["role"] for c in shown["context_screens"]][:2] == ["current", "predecessors"]
        assert shown["provenance"]["llm_call_id"] == shown["producer"]["call_id"]
        result = cli("tasks", "show", task["id"])
        assert result.exit_code == 0 and task["id"] in result.output and "provenance" in result.output
    close_all()


def test_bad_input_fails_before_any_flow(remembered, tmp_path):
    data_dir = _copy(remembered, tmp_path)
    with FakeOpenAIServer(tasks_reply) as server:
        cli = _cli(tmp_path, data_dir, server)
        for args, message in (
            (("synthesize", "--run", "nope"), "no run"),
            (("synthesize", "--run", "t1", "--apps", "com.example.none"), "no memory in run"),
            (("synthesize", "--run", "t1", "--strategy", "magic"), "magic"),
            (("tasks", "--run", "t1", "--app", "com.example.none"), "no tasks for app"),
            (("tasks", "show", "task_nope"), "no task"),
        ):
            result = cli(*args)
            assert result.exit_code == 2 and message in result.output, (args, result.output)
            close_all()
        store = store_for(data_dir)
        RunRepo(store).ensure_run("empty", {}, 0)
        close_all()
        result = cli("synthesize", "--run", "empty")
        assert result.exit_code == 2 and "has no memory yet" in result.output, result.output
        assert server.requests == []
        assert not [s for s in RunRepo(store_for(data_dir)).shards() if s.stage == "synthesize"]
    close_all()


def test_make_run_synthesizes_every_app_with_the_offline_generator(prefect_server, tmp_path):
    """`openmobile run` (what `make run` runs): explore, memory, synthesize, rollout, all offline. Every app has
    ≥ 5 accepted tasks, each with a valid goal; no two accepted tasks of an app at cosine ≥ 0.8; none
    over the cap; every task names the offline generator; a second synthesize costs nothing."""
    import numpy as np

    from openmobile_core.memory.embed import make_embedder
    from openmobile_core.sim.apps import user_packages

    close_all()
    data_dir = tmp_path / "data"
    runner = CliRunner()
    result = runner.invoke(app, ["--data-dir", str(data_dir), "run", "--run", "demo", "--sessions", "2"])
    assert result.exit_code == 0, result.output
    assert "accepted per app, with two examples" in result.output
    store = store_for(data_dir)
    repo = TaskRepo(store)
    embedder = make_embedder()
    cap = Settings().synthesis.cap_per_app
    for package in user_packages():
        accepted = repo.tasks("demo", package, "memory", "accepted")
        assert len(accepted) >= 5, (package, len(accepted))
        assert len(accepted) <= cap
        assert all(t.goal.status == "valid" and (t.goal.checks or t.goal.answer) for t in accepted), package
        assert {t.producer.model for t in accepted} == {"offline:composer"}
        v = embedder.embed([t.instruction for t in accepted])
        sims = v @ v.T - 2 * np.eye(len(accepted))
        assert float(sims.max()) < 0.8, package
        assert package in result.output  # the per-app table
    # The run ends with the rollout of the first accepted task per app under error intervention.
    assert "strategies of run demo over the" in result.output
    trajectories = TrajectoryRepo(store).trajectories("demo")
    assert {t.strategy for t in trajectories} == {"error_intervention"}
    assert len(trajectories) == ROLLOUT_LIMIT * len(user_packages())
    assert all(t.verified_success is not None for t in trajectories)
    # ... then exports them for LLaMA-Factory, analyses the run and writes its report.
    info = json.loads((data_dir / "export" / "dataset_info.json").read_text())
    assert info and "train: LLaMA-Factory" in result.output
    assert "report: open" in result.output and "AndroidWorld" in result.output
    index = data_dir / "report" / "demo" / "index.html"
    assert index.is_file() and (data_dir / "analysis" / "demo").is_dir()
    _check_report_in_a_browser(index.parent)
    calls, counts = store.count("llm_calls"), store.table_counts()
    close_all()
    result = runner.invoke(app, ["--data-dir", str(data_dir), "synthesize", "--run", "demo"])
    assert result.exit_code == 0, result.output
    store = store_for(data_dir)
    assert store.count("llm_calls") == calls and store.table_counts() == counts
    close_all()


def _check_report_in_a_browser(site) -> None:
    """The report of the `make run` data dir in headless Chromium: no console errors, every image
    resolves (only when Chromium is installed; `.ci/run` installs it under CI)."""
    from tests.unit.report_browser import CHROMIUM, Browser

    if CHROMIUM is None:
        return
    browser = Browser()
    try:
        for page in sorted(site.glob("*.html"))[:40]:
            check = browser.check(page)
            assert check.errors == [], f"{page.name}: {check.errors}"
            assert all(ok for _, ok in check.images), f"{page.name}: {check.images}"
    finally:
        browser.close()
