"""One persisted nearest-neighbour index per (run, app) over functionality embeddings.

Files: ``<data-dir>/index/<run>/<app>.bin`` (hnswlib, cosine space) and ``<app>.json`` (ids in label
order, model name, dim, count and a content hash over model + ids + vector bytes). ``IndexStore.ensure``
rebuilds only when the content hash differs from the sidecar's (or a file is missing or unreadable).
Queries on small indexes are answered exactly by brute force over the stored vectors.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import tempfile
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from openmobile_core.errors import StoreError

BRUTE_FORCE_MAX = 2048  # exact search below this size (benchmarks/bench_embed.py: brute force wins to ~5k)
_HNSW_M = 16
_HNSW_EF_CONSTRUCTION = 200
_SAFE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")

Hit = tuple[str, float]  # (id, cosine similarity)


def content_hash(ids: Sequence[str], vectors: np.ndarray, model_name: str) -> str:
    vectors = np.ascontiguousarray(vectors, dtype="<f4")
    h = hashlib.sha256()
    h.update(json.dumps([model_name, list(vectors.shape), list(ids)]).encode())
    h.update(vectors.tobytes())
    return h.hexdigest()


def _safe_name(name: str) -> str:
    if _SAFE.match(name):
        return name
    return "x-" + hashlib.sha256(name.encode()).hexdigest()[:24]


class VectorIndex:
    """An in-memory index: ``query`` returns the nearest ids with their cosine similarity."""

    def __init__(
        self,
        ids: Sequence[str],
        model_name: str,
        dim: int,
        digest: str,
        *,
        hnsw: object | None = None,
        vectors: np.ndarray | None = None,
        brute_force_max: int = BRUTE_FORCE_MAX,
    ) -> None:
        self.ids = tuple(ids)
        self.model_name = model_name
        self.dim = dim
        self.content_hash = digest
        self._hnsw = hnsw
        self._vectors = vectors
        self.brute_force_max = brute_force_max
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def vectors(self) -> np.ndarray:
        with self._lock:
            if self._vectors is None:
                if self._hnsw is None or not self.ids:
                    self._vectors = np.zeros((len(self.ids), self.dim), dtype=np.float32)
                else:
                    raw = self._hnsw.get_items(list(range(len(self.ids))))  # type: ignore[attr-defined]
                    self._vectors = np.asarray(raw, dtype=np.float32)
            return self._vectors

    def query(
        self, queries: np.ndarray, k: int, *, exclude: frozenset[str] | set[str] = frozenset()
    ) -> list[list[Hit]]:
        """For each query row (or one vector), up to ``k`` (id, cosine) best first, skipping ``exclude``."""
        q = np.asarray(queries, dtype=np.float32)
        if q.ndim == 1:
            q = q[None, :]
        if q.shape[1] != self.dim:
            raise ValueError(f"query has {q.shape[1]} dims, the index {self.dim}")
        n = len(self.ids)
        if n == 0 or k <= 0:
            return [[] for _ in range(q.shape[0])]
        want = min(n, k + len(exclude))
        if self._hnsw is None or n <= self.brute_force_max:
            sims = q @ self.vectors.T
            top = (
                np.argpartition(-sims, want - 1, axis=1)[:, :want]
                if want < n
                else np.tile(np.arange(n), (q.shape[0], 1))
            )
            vals = np.take_along_axis(sims, top, axis=1)
            order = np.lexsort((top, -vals), axis=-1)  # best first, ties by position
            top = np.take_along_axis(top, order, axis=1)
            vals = np.take_along_axis(vals, order, axis=1)
            rows = [
                [(self.ids[j], float(v)) for j, v in zip(top[i].tolist(), vals[i].tolist(), strict=True)]
                for i in range(q.shape[0])
            ]
        else:
            hnsw = self._hnsw
            hnsw.set_ef(max(64, 2 * want))  # type: ignore[attr-defined]
            labels, distances = hnsw.knn_query(q, k=want)  # type: ignore[attr-defined]
            rows = [
                [(self.ids[int(j)], float(1.0 - d)) for j, d in zip(labels[i], distances[i], strict=True)]
                for i in range(q.shape[0])
            ]
        return [[hit for hit in row if hit[0] not in exclude][:k] for row in rows]


@dataclass(frozen=True, slots=True)
class IndexFiles:
    bin: Path
    sidecar: Path


class IndexStore:
    """The index folder of a data dir. ``builds`` counts indexes built by this instance."""

    def __init__(self, data_dir: Path, *, brute_force_max: int = BRUTE_FORCE_MAX) -> None:
        self.root = Path(data_dir) / "index"
        self.brute_force_max = brute_force_max
        self.builds = 0

    def files(self, run_id: str, app: str) -> IndexFiles:
        folder = self.root / _safe_name(run_id)
        name = _safe_name(app)
        return IndexFiles(folder / f"{name}.bin", folder / f"{name}.json")

    def _sidecar(self, files: IndexFiles) -> dict | None:
        try:
            return json.loads(files.sidecar.read_text())
        except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
            return None

    def load(self, run_id: str, app: str) -> VectorIndex | None:
        """The persisted index, or None when it is missing or unreadable."""
        files = self.files(run_id, app)
        meta = self._sidecar(files)
        if meta is None or not files.bin.is_file():
            return None
        import hnswlib

        hnsw = None
        if meta["count"]:
            hnsw = hnswlib.Index(space="cosine", dim=int(meta["dim"]))
            try:
                hnsw.load_index(str(files.bin), max_elements=int(meta["count"]))
            except (RuntimeError, ValueError, OSError):
                return None
            if hnsw.get_current_count() != int(meta["count"]):
                return None
        return VectorIndex(
            meta["ids"],
            meta["model"],
            int(meta["dim"]),
            meta["content_hash"],
            hnsw=hnsw,
            brute_force_max=self.brute_force_max,
        )

    def ensure(
        self, run_id: str, app: str, ids: Sequence[str], vectors: np.ndarray, model_name: str
    ) -> tuple[VectorIndex, bool]:
        """The index for exactly these (ids, vectors, model): loaded when the files match, else built
        and persisted. Returns (index, whether it was built)."""
        vectors = np.ascontiguousarray(vectors, dtype=np.float32)
        if vectors.ndim != 2 or vectors.shape[0] != len(ids):
            raise ValueError(f"{len(ids)} ids but vectors of shape {vectors.shape}")
        if len(set(ids)) != len(ids):
            raise ValueError("index ids must be unique")
        digest = content_hash(ids, vectors, model_name)
        files = self.files(run_id, app)
        meta = self._sidecar(files)
        if meta is not None and meta.get("content_hash") == digest:
            loaded = self.load(run_id, app)
            if loaded is not None:
                loaded._vectors = vectors
                return loaded, False
        index = self._build(files, list(ids), vectors, model_name, digest)
        self.builds += 1
        return index, True

    def _build(
        self, files: IndexFiles, ids: list[str], vectors: np.ndarray, model_name: str, digest: str
    ) -> VectorIndex:
        import hnswlib

        dim = int(vectors.shape[1])
        files.bin.parent.mkdir(parents=True, exist_ok=True)
        hnsw = None
        # The sidecar goes first as "invalid" (it is the commit record): a crash mid-build leaves a
        # sidecar whose hash matches nothing, so the next ensure rebuilds.
        files.sidecar.unlink(missing_ok=True)
        if ids:
            hnsw = hnswlib.Index(space="cosine", dim=dim)
            hnsw.init_index(
                max_elements=len(ids), ef_construction=_HNSW_EF_CONSTRUCTION, M=_HNSW_M, random_seed=0
            )
            hnsw.set_num_threads(1)  # single-threaded insertion: the same input builds the same graph
            hnsw.add_items(vectors, np.arange(len(ids)))
            _atomic(files.bin, lambda tmp: hnsw.save_index(tmp))
        else:
            _atomic(files.bin, lambda tmp: Path(tmp).write_bytes(b""))
        meta = {
            "ids": ids,
            "model": model_name,
            "dim": dim,
            "count": len(ids),
            "content_hash": digest,
            "space": "cosine",
            "M": _HNSW_M,
            "ef_construction": _HNSW_EF_CONSTRUCTION,
        }
        _atomic(files.sidecar, lambda tmp: Path(tmp).write_text(json.dumps(meta)))
        return VectorIndex(
            ids, model_name, dim, digest, hnsw=hnsw, vectors=vectors, brute_force_max=self.brute_force_max
        )


def _atomic(target: Path, write) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, target)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise StoreError(f"cannot write {target}: {exc}", transient=True) from None
        raise
