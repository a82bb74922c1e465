"""Retrieval over one app's memory: the context the synthesis prompt is built from.

* short-term memory: the focal screen's neighbors in the transition graph — up to ``predecessors``
  screens leading to it and ``successors`` screens reached from it, most frequent transitions first
  (ties: the screen seen first), each with its representative screenshot and functionalities;
* long-term memory: up to ``long_term_k`` functionalities from OTHER screens of the same app, most
  related to the focal screen first — relevance is the highest cosine to any of the focal screen's
  functionality embeddings ("max"; "mean" averages) — kept greedily only while their cosine to every
  item already kept stays below ``diversity_threshold``. The focal screen's own functionalities seed
  that check (``novel_only``), so near-copies of what the screen already shows ("Navigate up" on every
  screen) are not retrieved: the point is distant but relevant features.

Everything works on plain records (``AppMemory``); ``load_app_memory`` fills one from the store.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from openmobile_core.config import MemoryConfig
from openmobile_core.memory.index import VectorIndex
from openmobile_core.store.db import Store
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.memory import FunctionalityRecord, Neighbor, ScreenRecord

Relevance = Literal["max", "mean"]


@dataclass(frozen=True, slots=True)
class NeighborContext:
    screen: ScreenRecord
    transition_count: int
    functionalities: tuple[FunctionalityRecord, ...]

    @property
    def screen_id(self) -> str:
        return self.screen.id

    @property
    def screenshot_sha(self) -> str:
        return self.screen.screenshot_sha


@dataclass(frozen=True, slots=True)
class ShortTermMemory:
    predecessors: tuple[NeighborContext, ...]
    successors: tuple[NeighborContext, ...]


@dataclass(frozen=True, slots=True)
class RetrievedFunctionality:
    functionality: FunctionalityRecord
    score: float  # relevance to the focal screen (cosine)


@dataclass(frozen=True, slots=True)
class ScreenContext:
    screen: ScreenRecord
    functionalities: tuple[FunctionalityRecord, ...]
    short_term: ShortTermMemory
    long_term: tuple[RetrievedFunctionality, ...]


@dataclass(frozen=True)
class AppMemory:
    """One app's memory M = (S, N, F) plus the functionality embeddings.

    ``vectors`` rows align with ``functionalities``; ``embedded[i]`` says whether row ``i`` has a
    vector of ``embedding_model`` (rows without one are never retrieved)."""

    app: str
    screens: tuple[ScreenRecord, ...]
    neighbors: tuple[Neighbor, ...]
    functionalities: tuple[FunctionalityRecord, ...]
    vectors: np.ndarray = field(repr=False)
    embedded: np.ndarray = field(repr=False)
    embedding_model: str | None = None

    @classmethod
    def build(
        cls,
        app: str,
        screens: Sequence[ScreenRecord],
        neighbors: Sequence[Neighbor],
        functionalities: Sequence[FunctionalityRecord],
        vectors: dict[str, np.ndarray] | np.ndarray | None = None,
        embedding_model: str | None = None,
    ) -> AppMemory:
        funcs = tuple(functionalities)
        if isinstance(vectors, np.ndarray):
            if vectors.shape[0] != len(funcs):
                raise ValueError(f"{len(funcs)} functionalities but {vectors.shape[0]} vectors")
            matrix = np.asarray(vectors, dtype=np.float32)
            embedded = np.ones(len(funcs), dtype=bool)
        else:
            given = vectors or {}
            dim = next((len(v) for v in given.values()), 0)
            matrix = np.zeros((len(funcs), dim), dtype=np.float32)
            embedded = np.zeros(len(funcs), dtype=bool)
            for i, f in enumerate(funcs):
                v = given.get(f.id)
                if v is not None:
                    matrix[i] = v
                    embedded[i] = True
        return cls(app, tuple(screens), tuple(neighbors), funcs, matrix, embedded, embedding_model)


class Retriever:
    def __init__(
        self,
        memory: AppMemory,
        *,
        predecessors: int = 1,
        successors: int = 3,
        long_term_k: int = 30,
        diversity_threshold: float = 0.8,
        relevance: Relevance = "max",
        novel_only: bool = True,
        index: VectorIndex | None = None,
    ) -> None:
        self.memory = memory
        self.predecessors = predecessors
        self.successors = successors
        self.long_term_k = long_term_k
        self.diversity_threshold = diversity_threshold
        self.relevance = relevance
        self.novel_only = novel_only
        self.index = index
        self._screens = {s.id: s for s in memory.screens}
        self._func_rows: dict[str, list[int]] = {}
        for i, f in enumerate(memory.functionalities):
            self._func_rows.setdefault(f.screen_id, []).append(i)
        self._row_of = {f.id: i for i, f in enumerate(memory.functionalities)}
        self._neighbors: dict[tuple[str, str], list[Neighbor]] = {}
        for n in memory.neighbors:
            self._neighbors.setdefault((n.screen_id, n.direction), []).append(n)

    @classmethod
    def from_config(
        cls, memory: AppMemory, config: MemoryConfig, index: VectorIndex | None = None
    ) -> Retriever:
        """From a ``MemoryConfig``."""
        return cls(
            memory,
            predecessors=config.predecessors,
            successors=config.successors,
            long_term_k=config.long_term_k,
            diversity_threshold=config.diversity_threshold,
            index=index,
        )

    def screen(self, screen_id: str) -> ScreenRecord:
        try:
            return self._screens[screen_id]
        except KeyError:
            raise KeyError(f"screen {screen_id!r} is not in the memory of {self.memory.app}") from None

    def functionalities_of(self, screen_id: str) -> tuple[FunctionalityRecord, ...]:
        return tuple(self.memory.functionalities[i] for i in self._func_rows.get(screen_id, []))

    # short-term -----------------------------------------------------------------------------------------
    def short_term(self, screen_id: str) -> ShortTermMemory:
        self.screen(screen_id)
        return ShortTermMemory(
            self._neighbor_contexts(screen_id, "predecessor", self.predecessors),
            self._neighbor_contexts(screen_id, "successor", self.successors),
        )

    def _neighbor_contexts(self, screen_id: str, direction: str, limit: int) -> tuple[NeighborContext, ...]:
        rows = [n for n in self._neighbors.get((screen_id, direction), []) if n.neighbor_id in self._screens]
        rows.sort(key=lambda n: (-n.transition_count, self._screens[n.neighbor_id].ordinal, n.neighbor_id))
        return tuple(
            NeighborContext(
                self._screens[n.neighbor_id], n.transition_count, self.functionalities_of(n.neighbor_id)
            )
            for n in rows[: max(0, limit)]
        )

    # long-term ------------------------------------------------------------------------------------------
    def long_term(self, screen_id: str, k: int | None = None) -> tuple[RetrievedFunctionality, ...]:
        self.screen(screen_id)
        k = self.long_term_k if k is None else k
        mem = self.memory
        if k <= 0 or not mem.functionalities or not mem.embedded.any():
            return ()
        focal_rows = [i for i in self._func_rows.get(screen_id, []) if mem.embedded[i]]
        candidate_mask = mem.embedded.copy()
        candidate_mask[self._func_rows.get(screen_id, [])] = False
        if not candidate_mask.any():
            return ()
        focal = mem.vectors[focal_rows]
        if focal.shape[0] == 0:
            # No annotated focal features: relate to the app as a whole (its centroid).
            centroid = mem.vectors[mem.embedded].mean(axis=0, keepdims=True)
            focal = centroid / max(float(np.linalg.norm(centroid)), 1e-12)
            seed = np.zeros((0, mem.vectors.shape[1]), dtype=np.float32)
        else:
            seed = focal if self.novel_only else np.zeros((0, mem.vectors.shape[1]), dtype=np.float32)
        use_index = (
            self.index is not None
            and self.relevance == "max"
            and self.index.model_name == mem.embedding_model
            and int(candidate_mask.sum()) > self.index.brute_force_max
        )
        if use_index:
            excluded = len(mem.functionalities) - int(candidate_mask.sum())
            return self._long_term_indexed(focal, seed, candidate_mask, k, excluded)
        rows = np.flatnonzero(candidate_mask)
        scores = self._relevance(focal, mem.vectors[rows])
        order = np.lexsort((rows, -scores))
        kept = self._diverse(rows[order], scores[order], seed, k)
        return tuple(RetrievedFunctionality(mem.functionalities[r], s) for r, s in kept)

    def _relevance(self, focal: np.ndarray, vectors: np.ndarray) -> np.ndarray:
        # A float32 product's last bits depend on the matrix's shape (BLAS kernels), so the indexed
        # path (a subset of rows) and the brute-force one would disagree on a score: compute in
        # float64 and keep float32 precision, so a score is the same whichever rows it came with.
        sims = focal.astype(np.float64) @ vectors.astype(np.float64).T
        reduced = sims.max(axis=0) if self.relevance == "max" else sims.mean(axis=0)
        return reduced.astype(np.float32).astype(np.float64)

    def _diverse(
        self, rows: np.ndarray, scores: np.ndarray, seed: np.ndarray, k: int
    ) -> list[tuple[int, float]]:
        """Walk ``rows`` best first, keeping one while its cosine to everything kept (and to ``seed``)
        stays below the threshold, until ``k`` are kept."""
        vectors = self.memory.vectors
        dim = vectors.shape[1]
        held = np.zeros((seed.shape[0] + k, dim), dtype=np.float32)
        held[: seed.shape[0]] = seed
        n_held = seed.shape[0]
        kept: list[tuple[int, float]] = []
        for row, score in zip(rows, scores, strict=True):
            v = vectors[row]
            if n_held and float((held[:n_held] @ v).max()) >= self.diversity_threshold:
                continue
            held[n_held] = v
            n_held += 1
            kept.append((int(row), float(score)))
            if len(kept) == k:
                break
        return kept

    def _long_term_indexed(
        self, focal: np.ndarray, seed: np.ndarray, candidate_mask: np.ndarray, k: int, excluded: int
    ) -> tuple[RetrievedFunctionality, ...]:
        """Candidates from the index: the union of each focal vector's top ``pool + excluded`` holds
        the global top ``pool`` candidates by max-relevance (exactly, for an exact index), so the
        greedy walk runs over that prefix; the pool grows until ``k`` are kept or all were seen."""
        assert self.index is not None
        mem = self.memory
        total = int(candidate_mask.sum())
        pool = max(8 * k, 64)
        while True:
            hits = self.index.query(focal, min(len(self.index), pool + excluded))
            found = {self._row_of[h] for row in hits for h, _ in row if h in self._row_of}
            rows = np.asarray(sorted(r for r in found if candidate_mask[r]), dtype=np.int64)
            if rows.size:
                scores = self._relevance(focal, mem.vectors[rows])
                order = np.lexsort((rows, -scores))
                rows, scores = rows[order][:pool], scores[order][:pool]
                kept = self._diverse(rows, scores, seed, k)
            else:
                kept = []
            if len(kept) >= k or pool >= len(self.index) or rows.size >= total:
                return tuple(RetrievedFunctionality(mem.functionalities[r], s) for r, s in kept)
            pool *= 4

    # everything ---------------------------------------------------------------------------------------
    def context(self, screen_id: str) -> ScreenContext:
        return ScreenContext(
            self.screen(screen_id),
            self.functionalities_of(screen_id),
            self.short_term(screen_id),
            self.long_term(screen_id),
        )


def load_app_memory(store: Store, run_id: str, app: str, embedding_model: str | None = None) -> AppMemory:
    """One app's memory from the store; vectors of ``embedding_model`` when given."""
    repo = MemoryRepo(store)
    vectors = repo.embeddings(run_id, app, embedding_model) if embedding_model else None
    return AppMemory.build(
        app,
        repo.screens(run_id, app),
        repo.neighbors(run_id, app),
        repo.functionalities(run_id, app),
        vectors,
        embedding_model,
    )
