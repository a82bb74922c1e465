"""Which trajectories and steps an export keeps, the train/validation split, and smart_resize."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from openmobile_core.export.coords import (
    MAX_PIXELS,
    MIN_PIXELS,
    from_resized,
    resized_size,
    smart_resize,
    to_resized,
)
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.select import select, successful
from openmobile_core.export.splits import assign
from openmobile_core.store.db import Store
from openmobile_core.store.records.rollout import TrajectoryRecord
from openmobile_core.store.rollout import TrajectoryRepo
from tests.unit.export_helpers import build_run


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    store = Store(tmp_path_factory.mktemp("data"))
    played = build_run(store)
    yield store, played
    store.close()


def _select(store, tmp_path, **kw):
    dropped: Counter[str] = Counter()
    kept = list(select(TrajectoryRepo(store), "r1", ExportOptions(out=tmp_path, **kw), dropped))
    return {s.trajectory.app.rsplit(".", 1)[-1]: s for s in kept}, dropped


def _traj(**kw) -> TrajectoryRecord:
    base = dict(
        id="t", run_id="r", task_id="k", app="a", strategy="expert", round=0, status="done",
        instruction="i", seed=0, steps=1, end_reason="terminated", expert_model="m",
    )  # fmt: skip
    return TrajectoryRecord(**{**base, **kw})


def test_success_levels_let_a_stronger_signal_veto_a_weaker_one():
    claimed_only = _traj(agent_claimed_success=True)
    checks_failed = _traj(agent_claimed_success=True, judge_success=True, verified_success=False)
    judged = _traj(agent_claimed_success=False, judge_success=True)
    assert [successful(claimed_only, lv) for lv in ("verified", "judge", "claimed")] == [False, False, True]
    assert [successful(checks_failed, lv) for lv in ("verified", "judge", "claimed")] == [False, False, False]
    assert [successful(judged, lv) for lv in ("verified", "judge", "claimed")] == [False, True, True]
    assert successful(_traj(success=True), "configured") and not successful(_traj(success=None), "configured")
    assert successful(_traj(success=False), "any")


def test_default_selection_keeps_successful_trajectories_with_an_expert_step(run, tmp_path):
    store, _ = run
    kept, dropped = _select(store, tmp_path)
    assert set(kept) == {"settings", "deskclock", "pro", "markor"}
    assert dropped == {
        "trajectory:no_expert_step": 1,  # the learner-only random switch
        "trajectory:not_successful_configured": 1,  # the failed task-list episode
        "step:learner_history_only": 4,
        "step:empty_rewritten_thought": 1,
    }
    assert kept["settings"].samples == (2, 4) and len(kept["settings"].steps) == 5
    assert kept["markor"].samples == (2, 3)
    assert kept["pro"].samples == (0, 1)  # self-evolution: the learner is the only policy
    assert kept["deskclock"].samples == (0, 1, 2, 3, 4)


def test_selection_filters_and_options(run, tmp_path):
    store, _ = run
    kept, _ = _select(store, tmp_path, sample_policies=("expert", "learner"))
    assert kept["settings"].samples == (0, 1, 2, 4)
    kept, dropped = _select(store, tmp_path, strategies=("error_intervention",))
    assert set(kept) == {"settings", "markor"} and "trajectory:no_expert_step" not in dropped
    kept, _ = _select(store, tmp_path, apps=("org.tasks",), min_success="any")
    assert set(kept) == {"tasks"}
    kept, dropped = _select(store, tmp_path, min_success="verified")
    assert "markor" not in kept and dropped["trajectory:not_successful_verified"] == 2
    kept, _ = _select(store, tmp_path, rewrite_reasoning=False)
    assert kept["settings"].samples == (2, 3, 4)  # the empty rewrite is ignored with the original thought


def test_failed_episodes_are_never_exported(run, tmp_path):
    store, played = run
    repo = TrajectoryRepo(store)
    t = next(t for t in played.trajectories if t.app == "net.gsantner.markor")
    steps = repo.steps(t.id)
    try:
        repo.replace(replace(t, status="failed", error="device lost"), steps)
        kept, dropped = _select(store, tmp_path, min_success="any")
        assert "markor" not in kept and dropped["trajectory:failed"] == 1
    finally:
        repo.replace(t, steps)


def test_split_is_deterministic_by_trajectory_or_app_and_never_empty():
    trajs = [_traj(id=f"t{i}", app=f"app{i % 4}") for i in range(200)]
    a = assign(trajs, 0.2, "trajectory", seed=3)
    assert a == assign(list(reversed(trajs)), 0.2, "trajectory", seed=3)
    assert 20 <= sum(v == "validation" for v in a.values()) <= 60
    assert a != assign(trajs, 0.2, "trajectory", seed=4)
    # adding trajectories never moves the ones already assigned
    more = assign([*trajs, *(_traj(id=f"n{i}") for i in range(50))], 0.2, "trajectory", seed=3)
    assert all(more[t.id] == a[t.id] for t in trajs)
    by_app = assign(trajs, 0.3, "app", seed=0)
    per_app = {t.app: {by_app[x.id] for x in trajs if x.app == t.app} for t in trajs}
    assert all(len(s) == 1 for s in per_app.values())  # a whole app goes to one split
    assert set(by_app.values()) == {"train", "validation"}
    two = [_traj(id="x"), _traj(id="y")]
    assert sorted(assign(two, 0.01).values()) == ["train", "validation"]
    assert sorted(assign(two, 0.99).values()) == ["train", "validation"]
    assert set(assign([_traj(id="x")], 0.5).values()) == {"train"}
    assert set(assign(trajs, 0.0).values()) == {"train"}


def test_smart_resize_known_sizes():
    assert smart_resize(2400, 1080) == (2408, 1092)
    assert smart_resize(1920, 1080) == (1932, 1092)
    assert resized_size((1080, 2400)) == (1092, 2408)
    assert smart_resize(10, 10) == (56, 56)
    h, w = smart_resize(8000, 6000)
    assert h * w <= MAX_PIXELS and h % 28 == 0 and w % 28 == 0


@given(st.integers(56, 5000), st.integers(56, 5000))
def test_smart_resize_bounds_and_round_trip(width, height):
    if max(width, height) / min(width, height) > 200:
        return
    h, w = smart_resize(height, width)
    assert h % 28 == 0 and w % 28 == 0
    assert MIN_PIXELS <= h * w <= MAX_PIXELS
    # the aspect ratio is kept up to the rounding to multiples of 28
    assert math.isclose(w / h, width / height, rel_tol=0.5)
    for px, py in ((0, 0), (width - 1, height - 1), (width // 3, height // 2)):
        x, y = to_resized((px, py), (width, height), (w, h))
        assert 0 <= x < w and 0 <= y < h
        bx, by = from_resized((x, y), (width, height), (w, h))
        # the executor's mapping lands within half a resized pixel (scaled) of the pixel
        assert abs(bx - px) <= max(1.0, width / w) and abs(by - py) <= max(1.0, height / h)
