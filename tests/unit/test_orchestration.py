"""Orchestration policy without a Prefect server: run seeds, shard plans, apps from the pool, retries,
and the entry's process-wide settings."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from flows.entry import run_settings
from flows.explore import explore_params, plan_explore, reconcile_params, shard_settings
from flows.memory import memory_params
from flows.rerun import plan_rerun
from flows.sharding import open_shards, plan_shards
from openmobile_core.config import DevicesConfig, OrchestrationConfig, Settings
from openmobile_core.device.pool import DevicePool, app_labels
from openmobile_core.errors import ConfigError, StoreError
from openmobile_core.store.runs import RunRepo
from tasks.retry import retry_if_transient, retry_options, with_retries
from tasks.runtime import close_all, store_for

ROOT = Path(__file__).resolve().parents[2]
SETTINGS_APP = "com.android.settings"
TASKS_APP = "org.tasks"


@pytest.fixture(autouse=True)
def _fresh_runtime():
    yield
    close_all()


def _settings(data_dir: Path, **extra) -> Settings:
    return Settings.model_validate({"data_dir": str(data_dir), **extra})


# one seed per run ---------------------------------------------------------------------------------
def test_an_existing_run_keeps_its_seed_and_refuses_another(data_dir):
    settings = _settings(data_dir)  # seed 0 by default
    RunRepo(store_for(data_dir)).ensure_run("r1", {}, seed=7)
    assert run_settings(settings, "r1", None).seed == 7
    assert run_settings(settings, "r1", 7).seed == 7
    with pytest.raises(ConfigError, match=r"created with seed 7; seed 0 conflicts"):
        run_settings(settings, "r1", 0)
    assert plan_explore(settings, "r1", [SETTINGS_APP]).settings.seed == 7
    with pytest.raises(ConfigError, match="seed 7"):
        plan_rerun(settings, "r1", seed=3)
    # A new run takes the seed asked for, else the configured one.
    assert run_settings(settings, "r2", 5).seed == 5 and run_settings(settings, "r2", None).seed == 0


def test_the_store_refuses_to_continue_a_run_with_another_seed(data_dir):
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("r1", {}, seed=7)
    with pytest.raises(StoreError, match="seed 7"):
        runs.ensure_run("r1", {}, seed=0)
    assert runs.get_run("r1")["seed"] == 7


def test_explicit_seed_is_only_what_a_file_env_or_flag_set(tmp_path):
    from openmobile_core.config import load_config

    assert "seed" not in load_config(None, {}, env={}).model_fields_set
    assert "seed" in load_config(None, {"seed": 0}, env={}).model_fields_set
    assert "seed" in load_config(None, {}, env={"OPENMOBILE_SEED": "3"}).model_fields_set
    cfg = tmp_path / "c.yaml"
    cfg.write_text("seed: 4\n")
    assert "seed" in load_config(cfg, {}, env={}).model_fields_set


# shard params --------------------------------------------------------------------------------------
def test_a_larger_budget_extends_a_shard_and_other_changes_are_refused():
    recorded = explore_params(Settings().explore.model_copy(update={"sessions_per_app": 2}))
    more = {**recorded, "sessions": 10}
    assert reconcile_params("app", recorded, more) == more
    assert reconcile_params("app", recorded, recorded) == recorded
    with pytest.raises(ConfigError, match="has 2 sessions; 1 would shrink it"):
        reconcile_params("app", recorded, {**recorded, "sessions": 1})
    with pytest.raises(ConfigError, match=r"steps 10.*steps 4"):
        reconcile_params("app", recorded, {**recorded, "steps": 4})
    with pytest.raises(ConfigError, match="policy 'random'"):
        reconcile_params("app", recorded, {**recorded, "policy": "frontier"})
    # Params recorded before the walk's weights were recorded: unknown keys are not invented.
    old = {"sessions": 2, "steps": 10, "policy": "random"}
    assert reconcile_params("app", old, more) == {**old, "sessions": 10}


def test_skip_done_rule_never_claims_what_it_skips(data_dir):
    settings = _settings(data_dir, explore={"sessions_per_app": 2})
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("r1", {}, 0)
    plan = plan_explore(settings, "r1", [SETTINGS_APP, TASKS_APP]).shards
    assert [w.app for w in plan.todo] == [SETTINGS_APP, TASKS_APP] and not plan.skipped
    open_shards(runs, plan)
    for work in plan.todo:
        runs.mark_done(work.shard_id)
    again = plan_explore(settings, "r1", [SETTINGS_APP, TASKS_APP]).shards
    assert again.skipped == (SETTINGS_APP, TASKS_APP) and not again.todo
    bigger = plan_explore(settings.with_overrides({"explore.sessions_per_app": 5}), "r1", [TASKS_APP])
    (work,) = bigger.shards.todo
    assert work.app == TASKS_APP and work.params["sessions"] == 5 and not bigger.shards.skipped
    # Planning writes nothing: the done shard still says 2 until the plan is opened.
    assert runs.shard(work.shard_id).params["sessions"] == 2
    open_shards(runs, bigger.shards)
    assert runs.shard(work.shard_id).params["sessions"] == 5
    assert runs.shard(work.shard_id).status == "done"  # the task marks it running, then done
    with pytest.raises(ConfigError, match="would shrink"):
        plan_explore(settings, "r1", [TASKS_APP])


def test_ensure_shard_keeps_recorded_params(data_dir):
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("r1", {}, 0)
    sid = runs.ensure_shard("r1", "explore", SETTINGS_APP, params={"sessions": 2})
    assert runs.ensure_shard("r1", "explore", SETTINGS_APP, params={"sessions": 10}) == sid
    assert runs.shard(sid).params == {"sessions": 2}


def test_shard_settings_take_the_shards_own_params():
    settings = Settings()
    params = {"sessions": 3, "steps": 4, "policy": "frontier", "scroll_weight": 1.5}
    one = shard_settings(settings, params)
    assert (one.explore.sessions_per_app, one.explore.steps, one.explore.policy) == (3, 4, "frontier")
    assert one.explore.scroll_weight == 1.5 and one.explore.element_weight == settings.explore.element_weight


def test_rerun_plan_keeps_each_failed_shards_own_params(data_dir):
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("r1", {}, 0)
    for app, params in (
        (SETTINGS_APP, {"sessions": 1, "steps": 2}),
        (TASKS_APP, {"sessions": 3, "steps": 5}),
    ):
        runs.mark_failed(runs.ensure_shard("r1", "explore", app, params=params), "DeviceDisconnectedError")
    runs.mark_failed(runs.ensure_shard("r1", "memory", SETTINGS_APP, params={}), "ModelError")
    plan = plan_rerun(_settings(data_dir), "r1")
    assert list(plan.failed) == ["explore", "memory"]  # the pipeline's order
    assert {s.app: s.params for s in plan.failed["explore"]} == {
        SETTINGS_APP: {"sessions": 1, "steps": 2},
        TASKS_APP: {"sessions": 3, "steps": 5},
    }
    runs.mark_failed(runs.ensure_shard("r1", "synthesis", SETTINGS_APP), "x")
    with pytest.raises(ConfigError, match="cannot rerun stage"):
        plan_rerun(_settings(data_dir), "r1")
    with pytest.raises(ConfigError, match="no run 'nope'"):
        plan_rerun(_settings(data_dir), "nope")


def test_memory_shards_rerun_when_their_inputs_change(data_dir):
    settings = _settings(data_dir)
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("r1", {}, 0)
    asked = {SETTINGS_APP: memory_params(settings, observations=20)}
    plan = plan_shards(runs, "r1", "memory", asked, lambda app, old, new: new)
    open_shards(runs, plan)
    runs.mark_done(plan.todo[0].shard_id)
    assert plan_shards(runs, "r1", "memory", asked, lambda app, old, new: new).skipped == (SETTINGS_APP,)
    grown = {SETTINGS_APP: memory_params(settings, observations=30)}
    assert len(plan_shards(runs, "r1", "memory", grown, lambda app, old, new: new).todo) == 1
    redo = plan_shards(runs, "r1", "memory", asked, lambda app, old, new: new, redo=True)
    assert [w.app for w in redo.todo] == [SETTINGS_APP] and not redo.skipped
    other = settings.with_overrides({"models.annotator.model": "openai/gpt-4o-mini"})
    changed = {SETTINGS_APP: memory_params(other, observations=20)}
    assert len(plan_shards(runs, "r1", "memory", changed, lambda app, old, new: new).todo) == 1


def test_memory_refuses_an_app_the_run_never_explored(data_dir):
    from flows.memory import memory_targets

    RunRepo(store_for(data_dir)).ensure_run("r1", {}, 0)
    with pytest.raises(ConfigError, match=r"com\.nope not explored in run 'r1'; explored: none"):
        memory_targets(_settings(data_dir), "r1", ["com.nope"])
    assert memory_targets(_settings(data_dir, memory={"per_app": False}), "r1", None) == ["*"]


# apps from the pool --------------------------------------------------------------------------------
def test_a_sim_pool_knows_its_apps_and_refuses_unknown_ones():
    labels = app_labels("sim:2", DevicesConfig())
    assert labels[SETTINGS_APP] == "Settings" and len(labels) == 8
    assert "com.google.android.apps.nexuslauncher" not in labels  # the launcher is not explored
    assert app_labels("sim:1", DevicesConfig(), f"{TASKS_APP}, {SETTINGS_APP}") == {
        TASKS_APP: labels[TASKS_APP],
        SETTINGS_APP: "Settings",
    }
    with pytest.raises(ConfigError, match=r"unknown app\(s\) com\.nope; the simulated phone has: ") as info:
        app_labels("sim:1", DevicesConfig(), ["com.nope", SETTINGS_APP])
    assert all(p in str(info.value) for p in labels)
    with pytest.raises(ConfigError, match="no app given"):
        app_labels("sim:1", DevicesConfig(), ",")
    assert DevicePool("sim:1").app_labels([SETTINGS_APP]) == {SETTINGS_APP: "Settings"}


def test_an_adb_pool_takes_apps_and_labels_from_the_config():
    bare = DevicesConfig(spec="adb:emulator-5554")
    assert app_labels(bare.spec, bare, ["com.example.mail"]) == {"com.example.mail": "com.example.mail"}
    with pytest.raises(ConfigError, match="'all' needs a list of packages"):
        app_labels(bare.spec, bare, "all")
    labelled = DevicesConfig(spec="adb:auto", app_labels={"com.example.mail": "Mail", "org.x": "X"})
    assert app_labels(labelled.spec, labelled, "all") == {"com.example.mail": "Mail", "org.x": "X"}
    with pytest.raises(ConfigError, match=r"devices\.app_labels has: com\.example\.mail, org\.x"):
        app_labels(labelled.spec, labelled, ["com.nope"])


def test_an_adb_pool_plan_never_imports_the_simulator(tmp_path):
    """What tasks/ and flows/ run for an adb pool (planning, labels, the task's text source) loads
    nothing from openmobile_core.sim: real devices do not depend on the simulator. On failure the
    message names the modules that pulled the simulator in."""
    code = f"""
import builtins, json, sys
importers = set()
real_import = builtins.__import__
def tracing_import(name, globals=None, locals=None, fromlist=(), level=0):
    here = (globals or {{}}).get("__name__", "?")
    if name.startswith("openmobile_core.sim") and not here.startswith("openmobile_core.sim"):
        importers.add(f"{{here}} -> {{name}}")
    return real_import(name, globals, locals, fromlist, level)
builtins.__import__ = tracing_import
from flows.explore import plan_explore
from flows import memory, pipeline, rerun  # noqa: F401
from openmobile_core.config import Settings
from tasks.runtime import text_source_for
s = Settings.model_validate({{"data_dir": {str(tmp_path / "d")!r}, "devices": {{"spec": "adb:emulator-5554"}}}})
plan = plan_explore(s, "r1", ["com.example.mail"])
text_source_for(plan.settings, "r1", "s1", app_names=plan.labels)
loaded = [m for m in sys.modules if m.startswith("openmobile_core.sim")]
print(json.dumps({{"loaded": loaded, "importers": sorted(importers)}}))
"""
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, env=_env(), check=True
    )
    found = json.loads(out.stdout.strip().splitlines()[-1])
    assert found == {"loaded": [], "importers": []}, found["importers"]


def _env() -> dict[str, str]:
    import os

    return {**os.environ, "PYTHONPATH": str(ROOT)}


# retries and process-wide settings ----------------------------------------------------------------
def test_retry_options_come_from_the_orchestration_config():
    options = retry_options(OrchestrationConfig(retries=3, retry_delay=2.0))
    assert options == {
        "retries": 3,
        "retry_delay_seconds": [2.0, 4.0, 8.0],
        "retry_condition_fn": retry_if_transient,
    }
    from tasks.explore import explore_app_task

    task = with_retries(explore_app_task, OrchestrationConfig(retries=1, retry_delay=0.5))
    assert task.retries == 1 and task.retry_delay_seconds == [0.5]
    assert task.retry_condition_fn is retry_if_transient


def test_litellm_settings_are_applied_by_the_entry_only():
    code = """
import json, sys
from openmobile_core.config import Settings
from openmobile_core.llm import transport
from flows.entry import configure_process
configure_process(Settings())  # offline: litellm is not even imported
offline = "litellm" in sys.modules
import litellm
before = (litellm.drop_params, litellm.suppress_debug_info, litellm.turn_off_message_logging)
transport.litellm_module()  # using the module changes nothing process-wide
used = (litellm.drop_params, litellm.suppress_debug_info, litellm.turn_off_message_logging)
configure_process(Settings.model_validate({"models": {"judge": {"model": "openai/x"}}}))
after = (litellm.drop_params, litellm.suppress_debug_info, litellm.turn_off_message_logging)
print(json.dumps([offline, before == used, after]))
"""
    env = {k: v for k, v in _env().items() if k != "LITELLM_LOCAL_MODEL_COST_MAP"}
    env["LITELLM_LOCAL_MODEL_COST_MAP"] = "True"  # never fetch the cost map in a test
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    offline, unchanged, after = json.loads(out.stdout.strip().splitlines()[-1])
    assert offline is False and unchanged is True and after == [True, True, True]


def test_the_core_reads_no_environment():
    """No ``os.environ`` / ``os.getenv`` / ``os.putenv`` in openmobile_core's code (the entry passes
    what it needs)."""
    import ast

    offenders = []
    for path in sorted((ROOT / "openmobile_core").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr in ("environ", "getenv", "putenv"):
                offenders.append(f"{path.relative_to(ROOT).as_posix()}:{node.lineno}")
            if (
                isinstance(node, ast.ImportFrom)
                and node.module == "os"
                and any(a.name in ("environ", "getenv", "putenv") for a in node.names)
            ):
                offenders.append(f"{path.relative_to(ROOT).as_posix()}:{node.lineno}")
    assert offenders == []
