"""The rollout stage end to end on the simulated phone with the offline backend: the paper's table
ordering measured on ≥ 40 accepted tasks under all four strategies, skip/redo, the rewrite of sample
steps, a killed shard rerun to the same rows, and the offline expert refused on a real device."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from openmobile_core.config import ModelsConfig, RolloutConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import ConfigError, DeviceDisconnectedError
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.offline.recipes import MODULES
from openmobile_core.rollout import stage as stage_module
from openmobile_core.rollout.backends import EpisodeBackends, episode_backends
from openmobile_core.rollout.stage import RolloutShardResult, episode_task, rollout_tasks
from openmobile_core.rollout.strategies import Seats
from openmobile_core.rollout.summary import format_table, strategy_table
from openmobile_core.sim.apps import all_apps
from openmobile_core.store import Store
from openmobile_core.store.records.rollout import TrajectoryRecord, trajectory_id
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.tasks import TaskRepo
from tests.fakes.planted import plant

RUN = "r1"
LABELS = {a.package: a.label for a in all_apps()}
# The planner's node budget per search, the same for every strategy (so the comparison stays fair);
# below the default to bound the test's time: a learner's detour costs a fresh search.
BUDGET = 800


def plant_tasks(store: Store, per_app: int, apps=tuple(MODULES)) -> dict[str, list[str]]:
    """Accepted tasks composed by the offline recipes (as the synthesis stage would), goals validated
    on the task's initial phone; ``per_app`` per app, one recipe each, seeds varied."""
    repo = TaskRepo(store)
    return {app: plant(repo, RUN, app, per_app, seed_of=lambda i: (7 * i) % 5) for app in apps}


def roll(store, device, tasks: dict[str, list[str]], config: RolloutConfig, **kw) -> list[RolloutShardResult]:
    client = ModelClient(ModelsConfig(), store=store, run_id=RUN)
    results = []
    for app, ids in tasks.items():
        one = rollout_tasks(
            store, client, device, run_id=RUN, app=app, app_label=LABELS[app], task_ids=ids,
            config=config, stable_timeout=2.0, shard_id=f"rollout:{app}", **kw,
        )  # fmt: skip
        results.append(one)
    return results


def rows(store: Store) -> tuple[list, list]:
    """Every trajectory and step as records, wall-clock latency zeroed (the only unseeded value)."""
    repo = TrajectoryRepo(store)
    trajectories = [dataclasses.replace(t, latency_s=0.0) for t in repo.trajectories(RUN)]
    steps = [dataclasses.replace(s, latency_s=0.0) for t in trajectories for s in repo.steps(t.id)]
    return trajectories, steps


@pytest.mark.slow
@pytest.mark.timeout(1200)  # ~2.5 min of CPU; the margin is for a loaded machine
def test_four_strategies_measure_the_papers_ordering(data_dir: Path, capsys) -> None:
    with Store(data_dir) as store:
        tasks = plant_tasks(store, per_app=5)
        ids = [t for ts in tasks.values() for t in ts]
        assert len(ids) >= 40
        device = SimDevice("sim-0", seed=11)
        for strategy in ("expert", "self_evolution", "random_switch", "error_intervention"):
            results = roll(store, device, tasks, RolloutConfig(strategy=strategy, planner_budget=BUDGET))
            assert sum(r.played for r in results) == len(ids)
        table = {r["strategy"]: r for r in strategy_table(TrajectoryRepo(store), RUN, ids)}
        with capsys.disabled():
            print("\n" + format_table(list(table.values())))
        assert set(table) == {"expert", "self_evolution", "random_switch", "error_intervention"}
        for r in table.values():
            assert r["trajectories"] == len(ids) and r["verified"] == len(ids)  # every one verified
        ei, ex, se = table["error_intervention"], table["expert"], table["self_evolution"]
        assert ei["er_per_trajectory"] > ex["er_per_trajectory"]
        assert ex["verified_success_rate"] > se["verified_success_rate"]
        assert ei["interventions"] > 0
        # Every trajectory respects the intervention budget; a takeover lasts ≥ 3 expert steps.
        repo = TrajectoryRepo(store)
        for t in repo.trajectories(RUN, strategy="error_intervention"):
            assert t.interventions <= 2
            steps = repo.steps(t.id)
            for s in steps:
                if s.intervention:
                    run = steps[s.index : s.index + 3]
                    assert all(x.actor == "expert" for x in run) or run[-1].index == steps[-1].index
        # Sample steps (expert steps of successful trajectories) were rewritten, by a labelled producer.
        expert_ok = [t for t in repo.trajectories(RUN, strategy="expert") if t.success]
        assert expert_ok
        for s in repo.steps(expert_ok[0].id):
            assert s.rewritten_thought and s.rewrite_producer is not None and s.rewrite_producer.is_offline
        # Self-evolution's learner plays alone: each of its steps is a sample, so each is rewritten.
        learner_ok = [t for t in repo.trajectories(RUN, strategy="self_evolution") if t.success]
        assert learner_ok
        assert all(s.actor == "learner" and s.rewritten_thought for s in repo.steps(learner_ok[0].id))
        # A second run skips every task and rewrites nothing again.
        again = roll(store, device, tasks, RolloutConfig(strategy="expert", planner_budget=BUDGET))
        assert sum(r.played for r in again) == 0 and sum(r.skipped for r in again) == len(ids)
        assert sum(r.rewritten for r in again) == 0


class _Killed(Exception):
    """The shard's process dies (not an error the factory handles)."""


class _Kill:
    """A policy that dies on the episode's third screen."""

    def __init__(self, inner) -> None:
        self.inner, self.actor, self.model = inner, inner.actor, inner.model

    def propose(self, view):
        if view.observation.index >= 2:
            raise _Killed("kill -9 mid-episode")
        return self.inner.propose(view)


class _Dying:
    """The real backends of one episode, with both policies killed mid-episode."""

    def __init__(self, inner: EpisodeBackends) -> None:
        self.inner, self.oracle, self.distance = inner, inner.oracle, inner.distance

    def seats(self) -> Seats:
        seats = self.inner.seats()
        return dataclasses.replace(seats, expert=_Kill(seats.expert), learner=_Kill(seats.learner))


@pytest.mark.slow
def test_killed_shard_reruns_to_the_same_rows(tmp_path: Path, monkeypatch) -> None:
    apps = ("com.android.settings", "org.tasks")
    config = RolloutConfig(strategy="error_intervention", planner_budget=BUDGET)
    with Store(tmp_path / "clean") as store:
        tasks = plant_tasks(store, per_app=4, apps=apps)
        roll(store, SimDevice(seed=5), tasks, config)
        clean = rows(store)
    assert len(clean[0]) == 8 and clean[1]

    started = {"n": 0}
    real = episode_backends

    def killing(client, device, task, cfg):
        started["n"] += 1
        backends = real(client, device, task, cfg)
        return _Dying(backends) if started["n"] == 3 else backends

    with Store(tmp_path / "killed") as store:
        tasks = plant_tasks(store, per_app=4, apps=apps)
        monkeypatch.setattr(stage_module, "episode_backends", killing)
        with pytest.raises(_Killed):
            roll(store, SimDevice(seed=5), tasks, config)
        assert len(TrajectoryRepo(store).trajectories(RUN)) == 2  # two written, the third lost whole
        monkeypatch.setattr(stage_module, "episode_backends", real)
        results = roll(store, SimDevice(seed=5), tasks, config)
        assert sum(r.skipped for r in results) == 2 and sum(r.played for r in results) == 6
        rerun = rows(store)
        n_steps = store.count("steps")
    assert rerun == clean
    assert n_steps == len(clean[1])  # no duplicate steps


def test_redo_replays_and_replaces(data_dir: Path) -> None:
    with Store(data_dir) as store:
        tasks = plant_tasks(store, per_app=2, apps=("com.android.settings",))
        config = RolloutConfig(strategy="expert")
        first = roll(store, SimDevice(), tasks, config)[0]
        steps_before = store.count("steps")
        assert first.played == 2 and first.steps == steps_before
        redo = roll(store, SimDevice(), tasks, config, redo=True)[0]
        assert redo.played == 2 and redo.skipped == 0
        assert store.count("steps") == steps_before and store.count("trajectories") == 2


def test_unknown_task_ids_are_a_clear_error(data_dir: Path) -> None:
    with Store(data_dir) as store:
        plant_tasks(store, per_app=1, apps=("com.android.settings",))
        with pytest.raises(ConfigError, match="not accepted tasks"):
            roll(store, SimDevice(), {"com.android.settings": ["nope"]}, RolloutConfig())
        assert store.count("trajectories") == 0


class _RealPhone:
    """Stands for a U2Device: anything that is not the simulated phone."""

    serial = "emulator-5554"


def test_offline_expert_on_a_real_device_is_a_config_error(data_dir: Path) -> None:
    with Store(data_dir) as store:
        ids = plant_tasks(store, per_app=1, apps=("com.android.settings",))["com.android.settings"]
        task = episode_task(TaskRepo(store).task(ids[0]), "Settings")
    backends = episode_backends(ModelClient(ModelsConfig()), _RealPhone(), task, RolloutConfig())
    assert backends.oracle is None and backends.distance(_RealPhone()) is None
    with pytest.raises(ConfigError, match=r"real one: set models\.expert\.model"):
        backends.seats()


def test_device_lost_on_every_attempt_fails_the_shard(data_dir: Path) -> None:
    from openmobile_core.config import SimConfig

    with Store(data_dir) as store:
        tasks = plant_tasks(store, per_app=1, apps=("com.android.settings",))
        device = SimDevice(config=SimConfig(disconnect_rate=1.0))
        with pytest.raises(DeviceDisconnectedError):
            roll(store, device, tasks, RolloutConfig(strategy="expert", episode_attempts=2))
        assert store.count("trajectories") == 0 and store.count("steps") == 0


def _traj(task: str, strategy: str, **kw) -> TrajectoryRecord:
    base = dict(
        id=trajectory_id(RUN, task, strategy, 0), run_id=RUN, task_id=task, app="a", strategy=strategy,
        round=0, status="done", instruction="i", seed=1, steps=4, end_reason="terminated",
        expert_model="offline:planner", verified_success=False, success=False, success_source="checks",
    )  # fmt: skip
    return TrajectoryRecord(**{**base, **kw})


def test_strategy_table_rows(data_dir: Path) -> None:
    with Store(data_dir) as store:
        repo = TrajectoryRepo(store)
        for t in (
            _traj("t1", "expert", success=True, verified_success=True, error_recoveries=1, cost=0.5),
            _traj("t2", "expert", steps=6, cost=0.25),
            _traj("t1", "error_intervention", error_recoveries=3, interventions=2, cost=None),
            _traj("t3", "error_intervention", status="failed", end_reason="policy_error", success=None,
                  verified_success=None),
        ):  # fmt: skip
            repo.replace(t, [])
        table = strategy_table(repo, RUN)
        assert [r["strategy"] for r in table] == ["expert", "error_intervention"]  # the paper's order
        ex, ei = table
        assert ex["trajectories"] == 2 and ex["success_rate"] == 0.5 and ex["verified_success_rate"] == 0.5
        assert ex["er_per_trajectory"] == 0.5 and ex["steps_per_trajectory"] == 5 and ex["cost"] == 0.75
        assert ei["failed"] == 1 and ei["success_rate"] == 0 and ei["verified"] == 1
        assert ei["cost"] is None  # an unknown price is not summed away
        only_t1 = strategy_table(repo, RUN, ["t1"])
        assert [r["trajectories"] for r in only_t1] == [1, 1]
        assert "error_intervention" in format_table(table)
