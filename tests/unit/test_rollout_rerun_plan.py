"""Which failed shards `openmobile rerun` re-submits: rollout's per-strategy stages belong to the
`rollout` family, come after the earlier stages, and `--stage` selects a stage or a family."""

from __future__ import annotations

import pytest

from flows.rerun import RERUNNERS, plan_rerun, stage_family
from flows.sharding import split_shard_name
from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError
from openmobile_core.store.runs import RunRepo
from tasks.runtime import close_all, store_for


@pytest.fixture()
def settings(data_dir):
    settings = Settings.model_validate({"data_dir": str(data_dir)})
    runs = RunRepo(store_for(data_dir))
    runs.ensure_run("r1", {}, 3)
    for stage, app, slice_ in (
        ("rollout.expert", "org.tasks", "1"),
        ("rollout.self_evolution.r1", "org.tasks", ""),
        ("synthesize", "org.tasks", ""),
        ("rollout.error_intervention", "com.android.settings", ""),
    ):
        sid = runs.ensure_shard("r1", stage, app, slice_, params={"strategy": stage.split(".")[-1]})
        runs.mark_failed(sid, "DeviceDisconnectedError: planted")
    runs.ensure_shard("r1", "rollout.random_switch", "org.tasks")  # pending, not failed
    yield settings
    close_all()


def test_rollout_stages_are_one_family_after_the_earlier_stages(settings):
    plan = plan_rerun(settings, "r1")
    assert list(plan.failed) == [
        "synthesize",
        "rollout.error_intervention",
        "rollout.expert",
        "rollout.self_evolution.r1",
    ]
    assert {stage_family(s) for s in plan.failed} <= set(RERUNNERS)
    [shard] = plan.failed["rollout.expert"]
    assert (shard.app, shard.slice) == ("org.tasks", "1")


def test_stage_selects_a_stage_or_a_family(settings):
    assert list(plan_rerun(settings, "r1", stages=["rollout"]).failed) == [
        "rollout.error_intervention",
        "rollout.expert",
        "rollout.self_evolution.r1",
    ]
    assert list(plan_rerun(settings, "r1", stages=["rollout.expert", "synthesize"]).failed) == [
        "synthesize",
        "rollout.expert",
    ]
    # A prefix that is not a whole stage name selects nothing.
    assert plan_rerun(settings, "r1", stages=["rollout.exp"]).failed == {}
    with pytest.raises(ConfigError, match="unknown stage"):
        plan_rerun(settings, "r1", stages=["export"])


def test_a_slice_is_part_of_the_shard_name():
    assert split_shard_name("org.tasks") == ("org.tasks", "")
    assert split_shard_name("org.tasks:2") == ("org.tasks", "2")
