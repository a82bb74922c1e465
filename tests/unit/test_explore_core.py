"""Exploration core on the simulated phone: policies, session recording, atomic writes, resume."""

from __future__ import annotations

import dataclasses
import random
from collections import Counter

import pytest

from openmobile_core.config import ExploreConfig, SimConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import DeviceDisconnectedError
from openmobile_core.explore.observe import observe
from openmobile_core.explore.policy import ExplorationLedger, Frontier, Move, RandomWalk
from openmobile_core.explore.session import SessionSpec, run_session
from openmobile_core.explore.shard import explore_app
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.llm.offline.text_input import HintTextInput
from openmobile_core.store import Store
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.records.exploration import TransitionRow
from openmobile_core.ui.actions import Action

SETTINGS = "com.android.settings"
TEXT = RoleTextSource(lambda req: HintTextInput().run(req).text)


def test_random_walk_weights_follow_the_paper():
    dev = SimDevice("sim-0", seed=0)
    dev.launch_app(SETTINGS)
    obs = observe(dev, 1.0)
    policy = RandomWalk(ExploreConfig())
    rng = random.Random(0)
    kinds = Counter(policy.choose(obs, ExplorationLedger(), rng).kind for _ in range(4000))
    element_share = (kinds["click"] + kinds["long_press"] + kinds["type"]) / 4000
    assert element_share == pytest.approx(10 / 19, abs=0.03)
    for kind in ("scroll_up", "scroll_down", "back"):
        assert kinds[kind] / 4000 == pytest.approx(3 / 19, abs=0.02)


def test_blacklisted_elements_are_not_chosen():
    dev = SimDevice("sim-0", seed=0)
    dev.launch_app(SETTINGS)
    obs = observe(dev, 1.0)
    memory = ExplorationLedger(blacklist={e.signature() for e in obs.interactable})
    policy = RandomWalk(ExploreConfig())
    rng = random.Random(1)
    assert all(policy.choose(obs, memory, rng).element is None for _ in range(200))


def test_frontier_tries_untried_first():
    dev = SimDevice("sim-0", seed=0)
    dev.launch_app(SETTINGS)
    obs = observe(dev, 1.0)
    memory = ExplorationLedger()
    first = Frontier(ExploreConfig()).choose(obs, memory, random.Random(0))
    assert memory.tried[first.signature or ""] == 0
    for e in obs.interactable:
        memory.tried[e.signature()] = 5
    # Untried scroll/back come before elements tried five times...
    picks = {Frontier(ExploreConfig()).choose(obs, memory, random.Random(i)).kind for i in range(30)}
    assert picks and picks <= {"back", "scroll_down", "scroll_up"}
    # ...and once those are tried too, the least-tried element wins every time.
    for kind in ("back", "scroll_down", "scroll_up"):
        memory.tried[Frontier.pseudo_key(Move(kind), obs)] = 5
    target = obs.interactable[0]
    memory.tried[target.signature()] = 1
    chosen = {Frontier(ExploreConfig()).choose(obs, memory, random.Random(i)).element for i in range(30)}
    assert chosen == {target}


def test_session_records_consistent_rows(data_dir):
    with Store(data_dir) as store:
        dev = SimDevice("sim-0", seed=0)
        spec = SessionSpec("r1", SETTINGS, 0, 10, run_seed=7)
        record, _ = run_session(
            dev, spec, RandomWalk(ExploreConfig()), ExplorationLedger(), TEXT, store.blobs
        )
        assert len(record.transitions) == 10
        obs_ids = {o.id for o in record.observations}
        for t in record.transitions:
            assert t.from_observation_id in obs_ids and t.to_observation_id in obs_ids
            Action.from_json(t.action)  # a valid mobile_use action
        for o in record.observations:
            assert store.blobs.exists(o.screenshot_sha) and o.gt_state_id
        # Rows cross into the store as frozen records, not dicts.
        assert isinstance(record.transitions[0], TransitionRow)
        with pytest.raises(dataclasses.FrozenInstanceError):
            record.transitions[0].changed = False  # type: ignore[misc]
        ExplorationRepo(store).write_session(record)
        assert store.count("transitions") == 10
        # Same spec on another device gives the same rows (the session's seed drives the phone).
        record2, _ = run_session(
            SimDevice("sim-9", seed=99),
            spec,
            RandomWalk(ExploreConfig()),
            ExplorationLedger(),
            TEXT,
            store.blobs,
        )
        assert [o.screenshot_sha for o in record2.observations] == [
            o.screenshot_sha for o in record.observations
        ]


def test_disconnect_mid_session_writes_nothing_and_resume_completes(data_dir):
    with Store(data_dir) as store:
        flaky = SimDevice("sim-0", seed=0, config=SimConfig(disconnect_rate=0.05))
        cfg = ExploreConfig(steps=10)
        with pytest.raises(DeviceDisconnectedError):
            for _ in range(20):  # some session eventually loses the device
                explore_app(
                    store,
                    flaky,
                    run_id="r1",
                    app=SETTINGS,
                    session_indices=range(6),
                    run_seed=1,
                    cfg=cfg,
                    text=TEXT,
                )
        repo = ExplorationRepo(store)
        done = repo.done_sessions("r1", SETTINGS)
        # No half-written session: every transition belongs to a complete session row.
        orphan = (
            store.cursor()
            .execute(
                "SELECT count(*) FROM transitions t WHERE NOT EXISTS (SELECT 1 FROM sessions s WHERE s.id = t.session_id)"
            )
            .fetchone()[0]
        )
        assert orphan == 0 and store.count("transitions") == 10 * len(done)
        healthy = SimDevice("sim-1", seed=0)
        result = explore_app(
            store,
            healthy,
            run_id="r1",
            app=SETTINGS,
            session_indices=range(6),
            run_seed=1,
            cfg=cfg,
            text=TEXT,
        )
        assert result.sessions_skipped == len(done)
        hits = store.cursor().execute("SELECT max(hits) FROM blacklist").fetchone()[0]
        assert hits is not None and hits > 1  # several sessions found the same dead element
        assert repo.done_sessions("r1", SETTINGS) == set(range(6))
        before = store.table_counts()
        explore_app(
            store,
            healthy,
            run_id="r1",
            app=SETTINGS,
            session_indices=range(6),
            run_seed=1,
            cfg=cfg,
            text=TEXT,
        )
        assert store.table_counts() == before


def test_leaving_the_app_is_recorded_and_relaunched(data_dir):
    with Store(data_dir) as store:
        dev = SimDevice("sim-0", seed=0)
        # Back-only walk leaves Settings from its main screen.
        cfg = ExploreConfig(element_weight=0, scroll_weight=0, back_weight=1, steps=4)
        record, stats = run_session(
            dev, SessionSpec("r1", SETTINGS, 0, 4, 3), RandomWalk(cfg), ExplorationLedger(), TEXT, store.blobs
        )
        assert stats.left_app == 4 and all(t.left_app for t in record.transitions)
        assert len(record.observations) == 1 + 2 * 4  # each exit: outside screen + relaunched screen
