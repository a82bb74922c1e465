"""Per-app vector index: persisted, rebuilt only when its content changes, queries agree."""

from __future__ import annotations

import numpy as np
import pytest

from openmobile_core.memory.embed import normalise
from openmobile_core.memory.index import IndexStore, VectorIndex, content_hash


def _vectors(n: int, dim: int = 32, seed: int = 0) -> np.ndarray:
    return normalise(np.random.default_rng(seed).normal(size=(n, dim)))


def test_index_is_persisted_and_not_rebuilt_when_unchanged(tmp_path):
    ids = [f"f{i}" for i in range(50)]
    vectors = _vectors(50)
    store = IndexStore(tmp_path)
    index, built = store.ensure("run1", "com.android.settings", ids, vectors, "m")
    assert built and store.builds == 1
    files = store.files("run1", "com.android.settings")
    assert files.bin == tmp_path / "index" / "run1" / "com.android.settings.bin"
    assert files.bin.is_file() and files.sidecar.is_file()
    mtimes = (files.bin.stat().st_mtime_ns, files.sidecar.stat().st_mtime_ns)

    again, built = store.ensure("run1", "com.android.settings", ids, vectors, "m")
    assert not built and store.builds == 1
    fresh = IndexStore(tmp_path)  # another process: reads the sidecar, does not rebuild
    _, built = fresh.ensure("run1", "com.android.settings", ids, vectors, "m")
    assert not built and fresh.builds == 0
    assert (files.bin.stat().st_mtime_ns, files.sidecar.stat().st_mtime_ns) == mtimes
    assert again.content_hash == index.content_hash == content_hash(ids, vectors, "m")

    changed = vectors.copy()
    changed[3] = _vectors(1, seed=9)[0]
    _, built = store.ensure("run1", "com.android.settings", ids, changed, "m")
    assert built
    _, built = store.ensure("run1", "com.android.settings", ids, changed, "other-model")
    assert built and store.builds == 3


def test_broken_files_are_rebuilt(tmp_path):
    ids, vectors = ["a", "b", "c"], _vectors(3)
    store = IndexStore(tmp_path)
    store.ensure("r", "app", ids, vectors, "m")
    files = store.files("r", "app")
    files.sidecar.write_text("{not json")
    _, built = store.ensure("r", "app", ids, vectors, "m")
    assert built
    files.bin.write_bytes(b"garbage")
    assert store.load("r", "app") is None
    _, built = store.ensure("r", "app", ids, vectors, "m")
    assert built and store.load("r", "app") is not None


def test_loaded_hnsw_index_answers_like_brute_force(tmp_path):
    n = 600
    ids = [f"f{i}" for i in range(n)]
    vectors = _vectors(n, dim=48, seed=1)
    store = IndexStore(tmp_path, brute_force_max=0)  # force the hnsw path
    store.ensure("r", "app", ids, vectors, "m")
    loaded = store.load("r", "app")
    assert loaded is not None and len(loaded) == n and loaded.dim == 48
    queries = _vectors(20, dim=48, seed=2)
    exact = VectorIndex(ids, "m", 48, "x", vectors=vectors).query(queries, 10)
    approx = loaded.query(queries, 10)
    recall = np.mean(
        [len({h for h, _ in a} & {h for h, _ in e}) / 10 for a, e in zip(approx, exact, strict=True)]
    )
    assert recall >= 0.95
    top = approx[0][0]
    assert top[1] == pytest.approx(float(vectors[ids.index(top[0])] @ queries[0]), abs=1e-4)
    assert np.allclose(loaded.vectors, vectors, atol=1e-6)  # stored vectors come back


def test_query_excludes_and_clamps(tmp_path):
    ids = ["a", "b", "c"]
    vectors = normalise(np.array([[1, 0], [0.9, 0.1], [0, 1]], dtype=np.float32))
    index, _ = IndexStore(tmp_path).ensure("r", "app", ids, vectors, "m")
    (hits,) = index.query(np.array([1.0, 0.0]), 10)
    assert [h for h, _ in hits] == ["a", "b", "c"]
    assert hits[0][1] == pytest.approx(1.0)
    (hits,) = index.query(np.array([1.0, 0.0]), 1, exclude={"a"})
    assert [h for h, _ in hits] == ["b"]
    empty, built = IndexStore(tmp_path).ensure("r", "empty", [], np.zeros((0, 2), dtype=np.float32), "m")
    assert built and empty.query(np.array([1.0, 0.0]), 5) == [[]]
    with pytest.raises(ValueError, match="dims"):
        index.query(np.array([1.0, 0.0, 0.0]), 1)
