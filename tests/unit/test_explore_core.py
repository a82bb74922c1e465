"""Exploration core on the simulated phone: policies, session recording, atomic writes, resume."""

from __future__ import annotations

import dataclasses
import random
from collections import Counter

import pytest

from openmobile_core.config import ExploreConfig, SimConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import DeviceDisconnectedError
from openmobile_core.explore.moves import plan
from openmobile_core.explore.observe import observe
from openmobile_core.explore.policy import ExplorationLedger, Frontier, Move, RandomWalk
from openmobile_core.explore.scroll import ScrollPositions
from openmobile_core.explore.session import SessionSpec, run_session
from openmobile_core.explore.shard import explore_app
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.llm.offline.text_input import HintTextInput
from openmobile_core.sim.apps import user_packages
from openmobile_core.store import Store
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.records.exploration import TransitionRow
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform

SETTINGS = "com.android.settings"
TEXT = RoleTextSource(lambda req: HintTextInput().run(req).text)


CONTACTS = "com.google.android.contacts"


def _explore(store: Store, device, app: str, sessions, run_seed: int, cfg: ExploreConfig | None = None, **kw):
    """``explore_app`` for run ``r1`` with the hint-based text source (default config unless ``cfg``)."""
    return explore_app(
        store,
        device,
        run_id="r1",
        app=app,
        session_indices=sessions,
        run_seed=run_seed,
        cfg=cfg or ExploreConfig(),
        text=TEXT,
        **kw,
    )


def _launch_screen(app: str):
    dev = SimDevice("sim-0", seed=0)
    dev.launch_app(app)
    return dev, observe(dev, 1.0)


def _kinds(obs, scrolls=None, n: int = 4000) -> Counter[str]:
    policy, rng = RandomWalk(ExploreConfig()), random.Random(0)
    return Counter(policy.choose(obs, ExplorationLedger(), rng, scrolls).kind for _ in range(n))


def test_random_walk_weights_follow_the_config_on_a_scrollable_screen():
    # Element 10 (the paper's click/type on interactable elements), scroll up/down and back 3 each (ours).
    _, obs = _launch_screen(CONTACTS)
    assert any(e.scrollable for e in obs.elements)
    kinds = _kinds(obs)
    element_share = (kinds["click"] + kinds["long_press"] + kinds["type"]) / 4000
    assert element_share == pytest.approx(10 / 19, abs=0.03)
    for kind in ("scroll_up", "scroll_down", "back"):
        assert kinds[kind] / 4000 == pytest.approx(3 / 19, abs=0.02)


def test_scroll_is_not_offered_where_nothing_scrolls():
    _, obs = _launch_screen(SETTINGS)
    assert not any(e.scrollable for e in obs.elements)
    kinds = _kinds(obs)
    assert kinds["scroll_up"] == kinds["scroll_down"] == 0
    assert kinds["back"] / 4000 == pytest.approx(3 / 13, abs=0.02)
    for policy in (RandomWalk(ExploreConfig()), Frontier(ExploreConfig())):
        ledger = ExplorationLedger(tried=Counter({e.signature(): 9 for e in obs.interactable}))
        moves = {policy.choose(obs, ledger, random.Random(i)).kind for i in range(200)}
        assert not moves & {"scroll_up", "scroll_down"}, policy.name


def test_a_list_is_scrolled_down_first_and_up_once_it_moved():
    dev, obs = _launch_screen(CONTACTS)
    positions = ScrollPositions()
    assert positions.offered(obs.elements) == ("scroll_down",)  # a screen opens at the top of its list
    assert set(_kinds(obs, positions.offered(obs.elements))) <= {
        "click",
        "long_press",
        "type",
        "scroll_down",
        "back",
    }
    seen_bottom = False
    for _ in range(30):
        before = obs
        step, _ = plan(Move("scroll_down"), before, CONTACTS, TEXT, random.Random(0))
        perform(dev, step.action)
        obs = observe(dev, 1.0)
        changed = obs.fingerprint() != before.fingerprint()
        positions.after("scroll_down", before.elements, changed)
        if not changed:
            seen_bottom = True
            break
        assert set(positions.offered(obs.elements)) == {"scroll_up", "scroll_down"}
    assert seen_bottom and positions.offered(obs.elements) == ("scroll_up",)
    # A move that changes the screen otherwise forgets what was known about the list.
    positions.after("click", obs.elements, True)
    assert positions.offered(obs.elements) == ("scroll_down",)


def test_blacklist_holds_the_elements_that_led_nowhere_or_out_of_the_app(data_dir):
    with Store(data_dir) as store:
        dev = SimDevice("sim-0", seed=0)
        for app in (SETTINGS, CONTACTS, "com.google.android.deskclock"):
            _explore(store, dev, app, range(3), 2)
        cur = store.cursor()
        blacklist = cur.execute("SELECT app, signature, label, hits FROM blacklist").fetchall()
        steps = cur.execute(
            "SELECT t.app, s.session_index, t.step, t.action_type, t.target_signature, t.target_label, t.changed, "
            "t.left_app FROM transitions t JOIN sessions s ON s.id = t.session_id ORDER BY t.app, 2, 3"
        ).fetchall()
    assert blacklist
    for app, signature, label, hits in blacklist:
        assert "@" not in signature and hits == 1  # an element, blacklisted once, never chosen again
        taken = [r for r in steps if r[0] == app and r[4] == signature]
        dead = [i for i, r in enumerate(taken) if not r[6] or r[7]]
        assert dead and label == taken[dead[0]][5], (app, label)
        # After the step that blacklisted it the walk never acts on it again.
        assert dead[0] == len(taken) - 1, (app, label, taken)
    # ...and every element step that changed nothing or left the app is on it.
    listed = {(a, s) for a, s, _, _ in blacklist}
    for app, _, _, _, signature, _, changed, left in steps:
        if signature is not None and (not changed or left):
            assert (app, signature) in listed


@pytest.mark.slow
def test_default_walk_wastes_under_a_tenth_of_its_steps(data_dir):
    """Issue 10: the default walk on the simulated phone changed nothing in about 30% of its steps."""
    with Store(data_dir) as store:
        dev = SimDevice("sim-0", seed=0)
        for app in user_packages():
            _explore(store, dev, app, range(2), 0)
        repo = ExplorationRepo(store)
        per_app = repo.noop_steps("r1")
        unchanged = store.cursor().execute("SELECT count(*) FROM transitions WHERE NOT changed").fetchone()[0]
        share = repo.noop_share("r1")
    assert sum(n for n, _ in per_app.values()) == unchanged
    assert sum(t for _, t in per_app.values()) == 2 * 10 * len(user_packages())
    assert share is not None and share < 0.10, per_app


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
                _explore(store, flaky, SETTINGS, range(6), 1, cfg=cfg)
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
        result = _explore(store, healthy, SETTINGS, range(6), 1, cfg=cfg)
        assert result.sessions_skipped == len(done)
        # The sessions share one blacklist: an element found dead is never chosen again.
        hits = store.cursor().execute("SELECT count(*), max(hits) FROM blacklist").fetchone()
        assert hits[0] > 0 and hits[1] == 1
        assert repo.done_sessions("r1", SETTINGS) == set(range(6))
        before = store.table_counts()
        _explore(store, healthy, SETTINGS, range(6), 1, cfg=cfg)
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


class _Killed(Exception):
    """Stands for the process dying (or the device failing) between two sessions."""


def _steps_of(store: Store) -> list[tuple]:
    return (
        store.cursor()
        .execute(
            "SELECT s.session_index, t.step, t.action, t.action_type, t.target_signature, t.changed, t.left_app, "
            "a.screenshot_sha, b.screenshot_sha FROM transitions t JOIN sessions s ON s.id = t.session_id "
            "JOIN observations a ON a.id = t.from_observation_id JOIN observations b ON b.id = t.to_observation_id "
            "ORDER BY 1, 2"
        )
        .fetchall()
    )


@pytest.mark.parametrize("policy", ["frontier", "random"])
def test_killed_and_resumed_shard_equals_an_uninterrupted_one(tmp_path, policy):
    cfg = ExploreConfig(policy=policy)
    app, sessions = SETTINGS, range(4)

    def shard(store: Store, device: SimDevice, on_session=None) -> None:
        _explore(store, device, app, sessions, 4, cfg=cfg, on_session=on_session)

    with Store(tmp_path / "whole") as whole:
        shard(whole, SimDevice("sim-0", seed=0))
        expected = _steps_of(whole)
        expected_blacklist = whole.cursor().execute("SELECT * FROM blacklist ORDER BY id").fetchall()

    def die_after_second(index: int) -> None:
        if index == 1:
            raise _Killed

    with Store(tmp_path / "resumed") as resumed:
        with pytest.raises(_Killed):
            shard(resumed, SimDevice("sim-0", seed=0), on_session=die_after_second)
        assert ExplorationRepo(resumed).done_sessions("r1", app) == {0, 1}
        shard(resumed, SimDevice("sim-7", seed=3))  # another device picks the shard up
        assert _steps_of(resumed) == expected
        assert (
            resumed.cursor().execute("SELECT * FROM blacklist ORDER BY id").fetchall() == expected_blacklist
        )


def test_ledger_replay_of_stored_steps_equals_the_live_ledger(data_dir):
    """A resumed shard's ledger (replayed from the store) is the one the live walk built."""
    with Store(data_dir) as store:
        repo = ExplorationRepo(store)
        live = ExplorationLedger()
        for index in range(3):
            spec = SessionSpec("r1", SETTINGS, index, 15, run_seed=3)
            record, _ = run_session(
                SimDevice("sim-0", seed=index), spec, RandomWalk(ExploreConfig()), live, TEXT, store.blobs
            )
            repo.write_session(record)
        replayed = ExplorationLedger.replay(repo.step_history("r1", SETTINGS))
        assert sum(live.tried.values()) == 45
        assert any("@" in key for key in live.tried)  # scroll/back moves were replayed by screen key
        assert replayed.tried == live.tried and replayed.blacklist == live.blacklist
