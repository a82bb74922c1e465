"""Retrieval: short-term neighbors by transition count, long-term memory diverse and from elsewhere."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from openmobile_core.memory.embed import SentenceTransformerEmbedder, normalise
from openmobile_core.memory.index import VectorIndex
from openmobile_core.memory.retrieval import AppMemory, Retriever
from openmobile_core.sim.catalog import catalog
from openmobile_core.store.records.memory import FunctionalityRecord, Neighbor, ScreenRecord

APP = "com.android.settings"


def _screen(i: int, sid: str | None = None) -> ScreenRecord:
    return ScreenRecord(sid or f"s{i}", "r", APP, f"o{i}", f"{i:064x}", "0" * 64, 1, i)


def _func(screen: str, i: int, description: str) -> FunctionalityRecord:
    return FunctionalityRecord(
        f"{screen}.f{i}", "r", APP, screen, i, "functionality", description[:20], description
    )


@pytest.fixture(scope="module")
def settings_memory() -> AppMemory:
    """The simulated Settings app's screen templates and functionality descriptions, embedded with
    MiniLM, plus a 'Navigate up' on every screen (the same feature everywhere)."""
    app = next(a for a in catalog()["apps"] if a["package"] == APP)
    screens, funcs = [], []
    for i, template in enumerate(app["templates"]):
        screens.append(_screen(i, template["id"]))
        descs = [f["description"] for f in template["functionalities"]] + [
            "Navigate up to the previous screen"
        ]
        funcs += [_func(template["id"], j, d) for j, d in enumerate(descs)]
    vectors = SentenceTransformerEmbedder().embed([f.description for f in funcs])
    return AppMemory.build(APP, screens, [], funcs, vectors, "all-MiniLM-L6-v2")


def _check_long_term(memory: AppMemory, retriever: Retriever, screen_id: str, k: int, threshold: float):
    items = retriever.long_term(screen_id)
    assert len(items) <= k
    assert all(r.functionality.screen_id != screen_id for r in items)
    row = {f.id: i for i, f in enumerate(memory.functionalities)}
    vecs = memory.vectors[[row[r.functionality.id] for r in items]]
    sims = vecs @ vecs.T
    assert all(sims[i, j] < threshold for i, j in itertools.combinations(range(len(items)), 2))
    scores = [r.score for r in items]
    assert scores == sorted(scores, reverse=True)  # most related first
    return items


def test_long_term_memory_on_the_settings_app(settings_memory):
    retriever = Retriever(settings_memory)
    for screen in settings_memory.screens:
        items = _check_long_term(settings_memory, retriever, screen.id, 30, 0.8)
        assert items  # there is always something elsewhere in the app
        focal = retriever.functionalities_of(screen.id)
        # "Navigate up" is on the focal screen itself: its copies elsewhere are not retrieved.
        assert not any(r.functionality.description.startswith("Navigate up") for r in items), screen.id
        assert focal


def test_long_term_respects_k_and_threshold_on_crowded_random_vectors():
    rng = np.random.default_rng(0)
    centres = normalise(rng.normal(size=(12, 16)))
    screens = [_screen(i) for i in range(40)]
    funcs, vecs = [], []
    for s in screens:
        for j in range(8):
            funcs.append(_func(s.id, j, f"feature {s.id} {j}"))
            vecs.append(centres[rng.integers(12)] + 0.15 * rng.normal(size=16))
    memory = AppMemory.build(APP, screens, [], funcs, normalise(np.array(vecs)), "m")
    for k, threshold in ((30, 0.8), (5, 0.8), (30, 0.3), (30, 0.99)):
        retriever = Retriever(memory, long_term_k=k, diversity_threshold=threshold)
        for s in screens[:10]:
            _check_long_term(memory, retriever, s.id, k, threshold)
    many = Retriever(memory, long_term_k=30, diversity_threshold=0.99, novel_only=False)
    assert len(many.long_term("s0")) == 30


def test_index_path_gives_the_same_answer_as_brute_force():
    rng = np.random.default_rng(1)
    screens = [_screen(i) for i in range(30)]
    funcs = [_func(s.id, j, f"f {s.id} {j}") for s in screens for j in range(6)]
    vectors = normalise(rng.normal(size=(len(funcs), 24)))
    memory = AppMemory.build(APP, screens, [], funcs, vectors, "m")
    exact_index = VectorIndex([f.id for f in funcs], "m", 24, "h", vectors=vectors, brute_force_max=0)
    plain = Retriever(memory, long_term_k=30, diversity_threshold=0.5)
    indexed = Retriever(memory, long_term_k=30, diversity_threshold=0.5, index=exact_index)
    for s in screens:
        assert indexed.long_term(s.id) == plain.long_term(s.id)


def test_hnsw_index_above_the_brute_force_cutoff_gives_the_brute_force_answers(tmp_path):
    from openmobile_core.memory.index import BRUTE_FORCE_MAX, IndexStore

    rng = np.random.default_rng(2)
    screens = [_screen(i) for i in range(420)]
    funcs = [_func(s.id, j, f"f {s.id} {j}") for s in screens for j in range(6)]
    centres = normalise(rng.normal(size=(40, 24)))
    vectors = normalise(centres[rng.integers(40, size=len(funcs))] + 0.3 * rng.normal(size=(len(funcs), 24)))
    assert len(funcs) - 6 > BRUTE_FORCE_MAX  # candidates of one focal screen: above the cut-off
    index, built = IndexStore(tmp_path).ensure("r", APP, [f.id for f in funcs], vectors, "m")
    assert built and index._hnsw is not None and len(index) > index.brute_force_max == BRUTE_FORCE_MAX
    # The index itself (hnswlib) finds the exact nearest neighbours here.
    probe = vectors[:5]
    exact = np.argsort(-(probe @ vectors.T), axis=1)[:, :10]
    assert [[h for h, _ in row] for row in index.query(probe, 10)] == [
        [funcs[j].id for j in row] for row in exact.tolist()
    ]
    memory = AppMemory.build(APP, screens, [], funcs, vectors, "m")
    plain = Retriever(memory, long_term_k=30, diversity_threshold=0.8)
    indexed = Retriever(memory, long_term_k=30, diversity_threshold=0.8, index=index)
    calls = []
    original = index.query
    index.query = lambda *a, **k: calls.append(1) or original(*a, **k)  # type: ignore[method-assign]
    for s in screens[:25]:
        got = indexed.long_term(s.id)
        assert len(got) == 30 and got == plain.long_term(s.id)
    assert len(calls) >= 25  # every answer came through the index


def test_unembedded_and_empty_cases():
    screens = [_screen(0), _screen(1)]
    funcs = [_func("s0", 0, "a"), _func("s1", 0, "b")]
    memory = AppMemory.build(APP, screens, [], funcs, {"s1.f0": np.array([1.0, 0.0], dtype=np.float32)}, "m")
    retriever = Retriever(memory)
    # s0's own feature has no vector: relevance falls back to the app centroid, s1's feature is found
    assert [r.functionality.id for r in retriever.long_term("s0")] == ["s1.f0"]
    assert retriever.long_term("s1") == ()  # s0's feature is not embedded: nothing to retrieve
    with pytest.raises(KeyError, match="not in the memory"):
        retriever.long_term("nope")


def test_short_term_memory_orders_by_transition_count():
    screens = [_screen(i) for i in range(6)]
    n = [
        Neighbor("s0", "s1", "predecessor", 2),
        Neighbor("s0", "s2", "predecessor", 5),
        Neighbor("s0", "s3", "successor", 1),
        Neighbor("s0", "s4", "successor", 4),
        Neighbor("s0", "s5", "successor", 1),
        Neighbor("s0", "s1", "successor", 4),
    ]
    funcs = [_func("s4", 0, "Open the alarm"), _func("s2", 0, "Go back home")]
    memory = AppMemory.build(APP, screens, n, funcs)
    st = Retriever(memory).short_term("s0")
    assert [(c.screen_id, c.transition_count) for c in st.predecessors] == [("s2", 5)]
    # ties on count: the screen seen first (lower ordinal) first
    assert [(c.screen_id, c.transition_count) for c in st.successors] == [("s1", 4), ("s4", 4), ("s3", 1)]
    assert st.successors[1].functionalities[0].description == "Open the alarm"
    assert st.successors[0].screenshot_sha == screens[1].screenshot_sha
    ctx = Retriever(memory, predecessors=0, successors=10).context("s0")
    assert ctx.short_term.predecessors == () and len(ctx.short_term.successors) == 4
    assert ctx.long_term == ()  # nothing embedded


def test_retriever_from_config():
    from openmobile_core.config import MemoryConfig

    memory = AppMemory.build(APP, [_screen(0)], [], [])
    r = Retriever.from_config(memory, MemoryConfig(long_term_k=7, successors=2, diversity_threshold=0.7))
    assert (r.long_term_k, r.successors, r.predecessors, r.diversity_threshold) == (7, 2, 1, 0.7)
