"""The memory flow on a real temporary Prefect server, after a small exploration of every app."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import Settings
from openmobile_core.sim.apps import user_packages
from openmobile_core.store.ids import stable_id
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.runs import RunRepo
from tasks.runtime import close_all, store_for

pytestmark = [pytest.mark.prefect, pytest.mark.slow]


@pytest.fixture(scope="module")
def explored(tmp_path_factory, prefect_server):
    from flows.explore import explore_flow

    data_dir = tmp_path_factory.mktemp("memory") / "data"
    settings = Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "devices": {"spec": "sim:2"},
            "orchestration": {"retries": 0, "retry_delay": 0},
        }
    )
    summary = explore_flow(run="m1", sessions_per_app=2, steps=8, config=settings.model_dump(mode="json"))
    assert not summary["failed"]
    yield settings
    close_all()


def test_memory_flow_builds_every_app_and_rerun_is_free(explored):
    from flows.memory import memory_flow

    settings = explored
    config = settings.model_dump(mode="json")
    summary = memory_flow(run="m1", config=config)
    assert sorted(summary["done"]) == sorted(user_packages()) and not summary["failed"], summary
    store = store_for(settings.data_dir)
    repo = MemoryRepo(store)
    screens = repo.screens("m1")
    assert screens and all(s.annotation_status == "done" for s in screens)
    with_funcs = {f.screen_id for f in repo.functionalities("m1")}
    assert {s.id for s in screens} <= with_funcs  # every unique screen has functionalities
    metrics = {(m["app"], m["name"]): m["value"] for m in RunRepo(store).metrics("m1", stage="memory")}
    seen = sum(v for (a, n), v in metrics.items() if n == "observations")
    pure = sum(metrics[(a, "purity")] * v for (a, n), v in metrics.items() if n == "observations")
    assert pure / seen >= 0.95
    _assert_dedup_against_ground_truth(store, metrics)
    calls_before = store.count("llm_calls")
    counts_before = store.table_counts()
    again = memory_flow(run="m1", config=config)
    assert not again["failed"]
    assert store.count("llm_calls") == calls_before  # no model call for annotated screens
    assert store.table_counts() == counts_before  # and no new rows anywhere


def _assert_dedup_against_ground_truth(store, metrics) -> None:
    """What dedup must give on the simulator: identical screenshots are one unique screen, no unique
    screen mixes two true states, so every app has at least as many unique screens as true states."""
    rows = (
        store.cursor()
        .execute(
            "SELECT o.app, o.screenshot_sha, o.gt_state_id, m.screen_id FROM observations o "
            "JOIN screen_members m ON m.observation_id = o.id WHERE o.run_id = 'm1'"
        )
        .fetchall()
    )
    screens_of_sha: dict[str, set[str]] = {}
    states_of_screen: dict[str, set[str]] = {}
    for _app, sha, state, screen in rows:
        screens_of_sha.setdefault(sha, set()).add(screen)
        states_of_screen.setdefault(screen, set()).add(state)
    assert all(len(s) == 1 for s in screens_of_sha.values())  # one screenshot, one unique screen
    mixed = {screen: states for screen, states in states_of_screen.items() if len(states) > 1}
    assert mixed == {}
    for a in user_packages():
        assert metrics[(a, "merged_clusters")] == 0, a
        assert metrics[(a, "clusters")] >= metrics[(a, "true_states")] > 0, a


def test_memory_cli_report_graph_show(explored, tmp_path):
    from flows.memory import memory_flow

    settings = explored
    memory_flow(run="m1", config=settings.model_dump(mode="json"))
    close_all()
    runner = CliRunner()
    base = ["--data-dir", str(settings.data_dir)]
    result = runner.invoke(app, [*base, "memory", "report", "--run", "m1", "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output)
    assert {r["app"] for r in rows} == set(user_packages()) and all(0 <= r["purity"] <= 1 for r in rows)
    out = tmp_path / "settings.graphml"
    result = runner.invoke(
        app, [*base, "memory", "graph", "--run", "m1", "--app", "com.android.settings", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
    root = ET.parse(out).getroot()
    assert root.findall(".//g:node", ns) and root.findall(".//g:edge", ns)
    store = store_for(settings.data_dir)
    screen = MemoryRepo(store).screens("m1", "com.android.settings")[0]
    close_all()
    result = runner.invoke(app, [*base, "memory", "show", screen.id, "--json"])
    assert result.exit_code == 0, result.output
    context = json.loads(result.output)
    assert context["screen"]["id"] == screen.id and context["functionalities"]
    assert 0 < len(context["long_term"]) <= 30 and len(context["successors"]) <= 3
    assert len(context["predecessors"]) <= 1
    result = runner.invoke(app, [*base, "memory", "show", "scr_nope"])
    assert result.exit_code == 1 and "no screen" in result.output


def test_global_dedup_is_one_shard_over_the_run(explored, tmp_path):
    import shutil

    from flows.memory import memory_flow

    close_all()
    data_dir = tmp_path / "global"
    shutil.copytree(explored.data_dir, data_dir)
    settings = explored.model_copy(update={"data_dir": data_dir}).with_overrides({"memory.per_app": False})
    summary = memory_flow(run="m1", config=settings.model_dump(mode="json"))
    assert list(summary["done"]) == ["*"] and not summary["failed"], summary
    store = store_for(data_dir)
    screens = MemoryRepo(store).screens("m1")
    assert {s.app for s in screens} == set(user_packages())
    assert all(s.annotation_status == "done" for s in screens)
    metrics = {m["name"]: m["value"] for m in RunRepo(store).metrics("m1", stage="memory") if m["app"] == "*"}
    assert metrics["purity"] >= 0.95


def test_configuring_an_annotator_model_reannotates_and_rows_say_who_made_them(explored, tmp_path):
    """After the offline memory (what `make run` builds), a model configured in openmobile.yaml
    re-annotates every screen through litellm's real path, and each row names its producer."""
    import shutil

    from flows.memory import memory_flow
    from openmobile_core.store.llm_calls import LlmCallRepo
    from tests.fakes.llm import elements_reply
    from tests.fakes.openai_server import FakeOpenAIServer

    close_all()
    data_dir = tmp_path / "models"
    shutil.copytree(explored.data_dir, data_dir)
    offline = explored.model_copy(update={"data_dir": data_dir})
    assert not memory_flow(run="m1", config=offline.model_dump(mode="json"))["failed"]
    store = store_for(data_dir)
    repo = MemoryRepo(store)
    screens = repo.screens("m1")
    assert {(f.producer.backend, f.producer.model) for f in repo.functionalities("m1")} == {
        ("offline", "offline:tree-annotator")
    }
    close_all()
    with FakeOpenAIServer(elements_reply) as server:
        config = tmp_path / "openmobile.yaml"
        config.write_text(
            "models:\n  annotator:\n    model: openai/fake-vlm\n"
            f"    api_base: {server.base_url}\n    max_retries: 2\n"
        )
        runner = CliRunner()
        base = ["--config", str(config), "--data-dir", str(data_dir)]
        result = runner.invoke(app, [*base, "memory", "--run", "m1"])
        assert result.exit_code == 0, result.output
        assert len(server.requests) == len(screens)  # every screen asked once, no --reannotate needed
        store = store_for(data_dir)
        repo = MemoryRepo(store)
        funcs = repo.functionalities("m1")
        assert {(f.producer.backend, f.producer.model) for f in funcs} == {("model", "openai/fake-vlm")}
        model_calls = {c.request_hash for c in LlmCallRepo(store).calls("m1") if c.model == "openai/fake-vlm"}
        assert {f.producer.call_id for f in funcs} == {stable_id("llm", h, "m1") for h in model_calls}
        assert all(s.annotation_producer.model == "openai/fake-vlm" for s in repo.screens("m1"))
        rows = (
            store.cursor()
            .execute(
                "SELECT DISTINCT producer_backend, producer_model FROM functionalities WHERE run_id = 'm1'"
            )
            .fetchall()
        )
        assert rows == [("model", "openai/fake-vlm")]
        close_all()
        # The same model again: nothing to do. Forced: asked again, past the response cache.
        server.reset_log()
        assert runner.invoke(app, [*base, "memory", "--run", "m1"]).exit_code == 0
        assert server.requests == []
        close_all()
        result = runner.invoke(app, [*base, "memory", "--run", "m1", "--reannotate"])
        assert result.exit_code == 0, result.output
        assert len(server.requests) == len(screens)
        close_all()
        screen = screens[0]
        result = runner.invoke(app, [*base, "memory", "show", screen.id, "--json"])
        assert result.exit_code == 0, result.output
        shown = json.loads(result.output)
        assert shown["screen"]["annotation_producer"]["model"] == "openai/fake-vlm"
        assert {f["producer"]["backend"] for f in shown["functionalities"] + shown["long_term"]} == {"model"}
    close_all()
