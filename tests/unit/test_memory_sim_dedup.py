"""Dedup on real simulator screenshots: clusters are pure against the simulator's ground truth."""

from __future__ import annotations

import random

from openmobile_core.config import MemoryConfig
from openmobile_core.memory.build import dedup_app
from openmobile_core.memory.dedup import greedy_dedup, greedy_reference
from openmobile_core.memory.phash import phash_png
from openmobile_core.memory.quality import dedup_quality
from openmobile_core.sim.apps import user_packages
from openmobile_core.sim.phone import Phone
from openmobile_core.store import Store
from openmobile_core.store.memory import MemoryRepo
from tests.unit.memory_sim_helpers import walk

STEPS_PER_APP = 15  # rendering and hashing (~0.1 s a screen) dominate the test's time


def _report(q) -> str:
    lines = [f"purity={q.purity:.3f} ari={q.ari:.3f} clusters={q.clusters} true_states={q.true_states}"]
    lines += [f"  merged in {m.representative_id}: {m.states}" for m in q.merged]
    return "\n".join(lines)


def test_dedup_of_every_app_is_pure():
    apps = user_packages()
    phone = Phone(seed=5)
    rng = random.Random(5)
    items, gt = [], {}
    for app in apps:
        for shot, _ in walk(phone, app, STEPS_PER_APP, rng):
            oid = f"{app}:{len(items)}"
            if shot.package != app:
                continue  # another app's screen (the launcher after leaving): not this app's memory
            items.append((oid, app, phash_png(shot.png)))
            gt[oid] = shot.state_id
    clusters = greedy_dedup(items)
    assert clusters == greedy_reference(items)
    quality = dedup_quality(clusters, gt)
    print(_report(quality))
    assert quality.purity >= 0.95, _report(quality)
    # Rendering noise splits states (a clock that ticks, a scroll offset) but never below the truth
    # by much: a merge of true states would show up as impurity above.
    assert quality.clusters >= quality.true_states
    assert all(m.app == c.app for c in clusters for m in c.members)  # per app: never across apps
    assert len(greedy_dedup(items, per_app=False)) <= len(clusters)


def test_dedup_app_through_the_store(tmp_path):
    from tests.unit.memory_sim_helpers import write_exploration

    app = "com.android.settings"
    with Store(tmp_path / "data") as store:
        write_exploration(store, "r1", app, sessions=2, steps=8, seed=2)
        outcome = dedup_app(store, "r1", app, MemoryConfig())
        assert outcome.quality.purity >= 0.95, _report(outcome.quality)
        assert outcome.observations + outcome.foreign == 18
        screens = MemoryRepo(store).screens("r1", app)
        assert len(screens) == len(outcome.clusters) >= 2
        assert sum(s.member_count for s in screens) == outcome.observations
