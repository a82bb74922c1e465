"""The memory repository and the store-backed steps: idempotent reruns, replace semantics,
annotation status kept, embeddings and index only when missing or changed, retrieval from the store."""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

from openmobile_core.config import MemoryConfig
from openmobile_core.memory.build import (
    app_graphml,
    dedup_app,
    embed_functionalities,
    ensure_app_index,
    hash_observations,
)
from openmobile_core.memory.embed import CallableEmbedder
from openmobile_core.memory.index import IndexStore
from openmobile_core.memory.retrieval import Retriever, load_app_memory
from openmobile_core.store import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.memory import FunctionalityWrite, MemoryRepo
from openmobile_core.store.runs import RunRepo
from tests.fakes.rows import observation_row, transition_row
from tests.fakes.screens import pattern_png

APP = "com.example.app"
RUN = "r1"


# session → [(pattern, package, ground truth)]; pattern 5 with a dot is a near-copy of 5
SESSIONS = [
    [(5, APP, "A"), (9, APP, "B"), (5, APP, "A"), (22, APP, "C")],
    [(5, APP, "A"), (9, APP, "B"), (40, "launcher", "L"), (22, APP, "C"), (-1, APP, "A")],
]


def _write(store: Store, sessions=SESSIONS) -> dict[str, str]:
    oids = {}
    for index, screens in enumerate(sessions):
        sid = stable_id("sess", RUN, APP, index)
        obs, trs = [], []
        for step, (pattern, package, gt) in enumerate(screens):
            oid = stable_id("obs", sid, step)
            oids[f"{index}.{step}"] = oid
            sha = store.blobs.put(pattern_png(5, dot=True) if pattern == -1 else pattern_png(pattern))
            obs.append(observation_row(RUN, sid, APP, step, sha, package=package, gt_state_id=gt))
            if step:
                trs.append(transition_row(RUN, sid, APP, step, "click", action={"type": "click"}))
        store.upsert("observations", obs)
        store.upsert("transitions", trs)
        store.upsert("sessions", [{"id": sid, "run_id": RUN, "app": APP, "session_index": index}])
    return oids


MEMORY_TABLES = (
    "screens",
    "screen_members",
    "neighbors",
    "functionalities",
    "observation_phashes",
    "metrics",
)


def _counts(store: Store) -> dict[str, int]:
    return {t: store.count(t) for t in MEMORY_TABLES}


def test_dedup_writes_screens_members_neighbors_and_reruns_add_nothing(data_dir):
    with Store(data_dir) as store:
        oids = _write(store)
        outcome = dedup_app(store, RUN, APP, MemoryConfig())
        assert outcome.foreign == 1 and outcome.skipped == () and outcome.observations == 8
        assert outcome.hashed == 4  # distinct screenshots: 5, 9, 22, 5-with-a-dot
        assert (outcome.quality.purity, outcome.quality.clusters, outcome.quality.true_states) == (1.0, 3, 3)
        repo = MemoryRepo(store)
        screens = repo.screens(RUN, APP)
        assert [(s.ordinal, s.member_count, s.gt_state_id) for s in screens] == [
            (0, 4, "A"),
            (1, 2, "B"),
            (2, 2, "C"),
        ]
        assert screens[0].representative_observation_id == oids["0.0"]
        assert screens[0].screenshot_sha == repo.observation_sha(oids["0.0"])
        members = repo.members(screens[0].id)
        assert [m for m, _ in members] == [oids["0.0"], oids["0.2"], oids["1.0"], oids["1.4"]]
        a, b, c = (s.id for s in screens)
        nbrs = {
            (n.screen_id, n.neighbor_id, n.direction): n.transition_count for n in repo.neighbors(RUN, APP)
        }
        # A→B twice, B→A once, A→C once, C→A once; B→launcher→C is dropped (the launcher is not this app)
        assert nbrs[(a, b, "successor")] == 2 and nbrs[(b, a, "predecessor")] == 2
        assert nbrs[(b, a, "successor")] == 1 and nbrs[(a, c, "successor")] == 1
        assert nbrs[(c, a, "successor")] == 1
        assert not any(k[0] == b and k[1] == c for k in nbrs)
        metrics = {m["name"]: m["value"] for m in RunRepo(store).metrics(RUN, "memory")}
        assert metrics["purity"] == 1.0 and metrics["clusters"] == 3 and metrics["foreign"] == 1

        before = _counts(store)
        again = dedup_app(store, RUN, APP, MemoryConfig())
        assert again.hashed == 0  # every hash came from the cache
        assert _counts(store) == before
        assert [s.id for s in repo.screens(RUN, APP)] == [a, b, c]


def test_annotations_survive_a_rerun_and_vanish_with_their_screen(data_dir):
    with Store(data_dir) as store:
        _write(store)
        dedup_app(store, RUN, APP, MemoryConfig())
        repo = MemoryRepo(store)
        a, b, c = repo.screens(RUN, APP)
        ids = repo.replace_functionalities(
            RUN,
            a.id,
            [
                FunctionalityWrite("functionality", "Open", "Open the thing"),
                FunctionalityWrite("data", "Bob", "A contact"),
            ],
        )
        repo.mark_annotation_failed(b.id, "model said nonsense")
        assert [s.id for s in repo.screens_to_annotate(RUN, APP)] == [b.id, c.id]
        assert repo.screen(b.id).annotation_error == "model said nonsense"
        # the same annotation again: same ids, no new rows
        assert (
            repo.replace_functionalities(
                RUN,
                a.id,
                [
                    FunctionalityWrite("functionality", "Open", "Open the thing"),
                    FunctionalityWrite("data", "Bob", "A contact"),
                ],
            )
            == ids
        )
        assert store.count("functionalities") == 2

        dedup_app(store, RUN, APP, MemoryConfig())
        assert repo.screen(a.id).annotation_status == "done"
        assert repo.screen(b.id).annotation_status == "failed"
        assert [f.id for f in repo.functionalities(RUN, APP)] == ids

        # With a threshold of 1.0 the near-copy of A gets its own cluster: A stays (same representative).
        dedup_app(store, RUN, APP, MemoryConfig(similarity_threshold=1.0))
        assert len(repo.screens(RUN, APP)) >= 3 and repo.screen(a.id) is not None
        # Drop A's first observation: A's representative changes, so screen A is gone
        with store.transaction() as cur:
            cur.execute("DELETE FROM observations WHERE id = ?", [a.representative_observation_id])
        dedup_app(store, RUN, APP, MemoryConfig())
        assert repo.screen(a.id) is None
        assert store.count("functionalities") == 0  # went with their screen
        assert store.count("screen_members", "screen_id = ?", [a.id]) == 0


def test_unreadable_screenshots_are_skipped_not_fatal(data_dir):
    with Store(data_dir) as store:
        oids = _write(store)
        bad = MemoryRepo(store).observation_sha(oids["0.1"])
        path = store.blobs.path(bad)
        path.write_bytes(b"x" * path.stat().st_size)  # corrupt in place: its bytes no longer hash to its name
        outcome = dedup_app(store, RUN, APP, MemoryConfig())
        skipped = dict(outcome.skipped)
        assert oids["0.1"] in skipped and oids["1.1"] in skipped  # the same screenshot
        assert "BlobCorruptError" in skipped[oids["0.1"]]
        assert outcome.observations == 6


def test_phash_cache_is_per_spec(data_dir):
    with Store(data_dir) as store:
        _write(store)
        obs = MemoryRepo(store).observations(RUN, APP)
        plain, _, n1 = hash_observations(store, RUN, obs)
        masked, _, n2 = hash_observations(store, RUN, obs, mask_status_bar=True)
        assert n1 == n2 == 5 and len(plain) == len(masked) == 9
        _, _, n3 = hash_observations(store, RUN, obs, mask_status_bar=True)
        assert n3 == 0
        assert store.count("observation_phashes") == 18


def _fake_embedder(calls: list[int]) -> CallableEmbedder:
    def fn(texts: list[str]) -> list[list[float]]:
        calls.append(len(texts))
        # a distinct pseudo-random direction per text
        return [np.random.default_rng(zlib.crc32(t.encode())).normal(size=8).tolist() for t in texts]

    return CallableEmbedder("fake-embed", fn)


def test_embeddings_index_and_retrieval_from_the_store(data_dir):
    with Store(data_dir) as store:
        _write(store)
        dedup_app(store, RUN, APP, MemoryConfig())
        repo = MemoryRepo(store)
        a, b, c = repo.screens(RUN, APP)
        for screen, texts in (
            (a, ["Open settings", "Search"]),
            (b, ["Add item", "Delete item"]),
            (c, ["Zoom in"]),
        ):
            repo.replace_functionalities(
                RUN, screen.id, [FunctionalityWrite("functionality", t, t) for t in texts]
            )
        calls: list[int] = []
        embedder = _fake_embedder(calls)
        assert embed_functionalities(store, RUN, APP, embedder) == 5
        assert embed_functionalities(store, RUN, APP, embedder) == 0  # nothing missing: no model call
        assert calls == [5]
        vectors = repo.embeddings(RUN, APP, "fake-embed")
        assert len(vectors) == 5 and all(abs(np.linalg.norm(v) - 1) < 1e-5 for v in vectors.values())

        index_store = IndexStore(data_dir)
        index, built = ensure_app_index(store, RUN, APP, "fake-embed", index_store=index_store)
        assert built and len(index) == 5
        _, built = ensure_app_index(store, RUN, APP, "fake-embed", index_store=index_store)
        assert not built

        memory = load_app_memory(store, RUN, APP, "fake-embed")
        ctx = Retriever(memory, index=index).context(a.id)
        assert [f.label for f in ctx.functionalities] == ["Open settings", "Search"]
        assert [n.screen_id for n in ctx.short_term.predecessors] == [
            b.id
        ]  # B→A once, C→A once: B seen first
        assert [n.screen_id for n in ctx.short_term.successors] == [b.id, c.id]
        assert ctx.short_term.successors[0].functionalities[0].label == "Add item"
        assert ctx.long_term and all(r.functionality.screen_id != a.id for r in ctx.long_term)

        # a changed annotation re-embeds only what changed, and the index follows
        repo.replace_functionalities(RUN, c.id, [FunctionalityWrite("functionality", "Zoom out", "Zoom out")])
        assert embed_functionalities(store, RUN, APP, embedder) == 1
        _, built = ensure_app_index(store, RUN, APP, "fake-embed", index_store=index_store)
        assert built


def test_graphml_from_the_store(data_dir):
    with Store(data_dir) as store:
        _write(store)
        dedup_app(store, RUN, APP, MemoryConfig())
        root = ET.fromstring(app_graphml(store, RUN, APP))
        ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
        assert len(root.findall("g:graph/g:node", ns)) == 3
        counts = sorted(
            int(d.text) for e in root.findall("g:graph/g:edge", ns) for d in e if d.get("key") == "e0"
        )
        assert counts == [1, 1, 1, 2]


def test_replace_functionalities_of_an_unknown_screen_fails(data_dir):
    with Store(data_dir) as store, pytest.raises(KeyError):
        MemoryRepo(store).replace_functionalities(RUN, "screen_nope", [])


def test_global_dedup_covers_the_whole_run(data_dir):
    with Store(data_dir) as store:
        _write(store)
        with pytest.raises(ValueError, match="whole run"):
            dedup_app(store, RUN, APP, MemoryConfig(per_app=False))
        outcome = dedup_app(store, RUN, None, MemoryConfig(per_app=False))
        assert len(outcome.clusters) == 3
        assert {m["app"] for m in RunRepo(store).metrics(RUN, "memory")} == {"*"}
