"""Store-backed steps of the memory stage for one shard (an app, or the whole run in global mode):
hash → dedup → graph → write (+ quality metrics), embed functionalities, build the app's index.

Each step is idempotent: hashes are cached per hash spec, the dedup result replaces the previous one
in one transaction, only functionalities without a vector of the model are embedded, and the index
is rebuilt only when its content changed. Annotation (the model call) is not here.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from openmobile_core.config import MemoryConfig
from openmobile_core.errors import ImageDecodeError, StoreError
from openmobile_core.memory.dedup import Cluster, HashedScreen, greedy_dedup
from openmobile_core.memory.embed import Embedder
from openmobile_core.memory.graph import Edge, build_edges, neighbors_from_edges, to_graphml
from openmobile_core.memory.index import IndexStore, VectorIndex
from openmobile_core.memory.phash import STATUS_BAR_FRACTION, phash_png, phash_spec
from openmobile_core.memory.quality import DedupQuality, dedup_quality
from openmobile_core.store.db import Store
from openmobile_core.store.memory import MemoryRepo, ScreenWrite
from openmobile_core.store.records.memory import ObservationRecord
from openmobile_core.store.runs import RunRepo

log = logging.getLogger(__name__)

STAGE = "memory"
ALL_APPS = "*"  # the metrics' app key for a whole-run (global) shard


@dataclass(frozen=True, slots=True)
class DedupOutcome:
    app: str | None  # None: every app of the run
    observations: int  # observations clustered
    foreign: int  # observations of another foreground package, left out
    skipped: tuple[tuple[str, str], ...]  # (observation id, why) for unreadable screenshots
    hashed: int  # screenshots hashed now (the rest came from the cache)
    clusters: tuple[Cluster, ...]
    screen_ids: dict[str, str]  # representative observation id → screen id
    edges: tuple[Edge, ...]
    quality: DedupQuality


def hash_observations(
    store: Store,
    run_id: str,
    observations: Iterable[ObservationRecord],
    *,
    hash_size: int = 16,
    mask_status_bar: bool = False,
    status_bar_fraction: float = STATUS_BAR_FRACTION,
    max_workers: int = 2,
) -> tuple[dict[str, str], dict[str, str], int]:
    """pHash per observation, from the cache or computed (once per distinct screenshot) and cached.
    Returns (hashes, failures: observation id → reason, how many screenshots were hashed now)."""
    repo = MemoryRepo(store)
    spec = phash_spec(hash_size, mask_status_bar, status_bar_fraction)
    observations = list(observations)
    cached = repo.phashes(run_id, spec)
    out = {o.id: cached[o.id] for o in observations if o.id in cached}
    todo = [o for o in observations if o.id not in out]
    by_sha: dict[str, list[str]] = {}
    for o in todo:
        by_sha.setdefault(o.screenshot_sha, []).append(o.id)

    def one(sha: str) -> tuple[str, str | None, str | None]:
        try:
            data = store.blobs.get(sha, "png")
            value = phash_png(
                data, hash_size=hash_size, mask=mask_status_bar, mask_fraction=status_bar_fraction
            )
            return sha, value, None
        except (StoreError, ImageDecodeError) as exc:
            return sha, None, f"{type(exc).__name__}: {exc}"

    failures: dict[str, str] = {}
    new: dict[str, str] = {}
    shas = list(by_sha)
    if shas:
        with ThreadPoolExecutor(max_workers=max(1, max_workers)) as pool:
            for sha, value, error in pool.map(one, shas):
                for oid in by_sha[sha]:
                    if value is None:
                        failures[oid] = error or "unreadable"
                    else:
                        new[oid] = value
        repo.put_phashes(run_id, spec, new)
    out.update(new)
    return out, failures, len(shas)


def dedup_app(
    store: Store,
    run_id: str,
    app: str | None,
    config: MemoryConfig,
    *,
    include_foreign: bool = False,
    max_workers: int = 2,
) -> DedupOutcome:
    """Dedup one app's observations (``app=None``: the whole run, per app or globally as configured),
    write screens / members / neighbors (replacing this scope's previous result), store the quality
    metrics under stage ``memory`` (app ``*`` for the whole run), return what happened.

    First-seen order is app, session index, step. Observations whose foreground package is not the
    explored app (the launcher after leaving it, another app) are left out unless ``include_foreign``;
    an unreadable screenshot is skipped and reported, never fatal."""
    if not config.per_app and app is not None:
        raise ValueError("global dedup (memory.per_app = false) runs over the whole run: pass app=None")
    repo = MemoryRepo(store)
    observations = repo.observations(run_id, app)
    foreign = 0
    if not include_foreign:
        # A screen of another app (the launcher after leaving, another app) is not this app's memory.
        kept = [o for o in observations if o.package is None or o.package == o.app]
        foreign = len(observations) - len(kept)
        observations = kept
    hashes, failures, hashed = hash_observations(
        store,
        run_id,
        observations,
        hash_size=config.phash_size,
        mask_status_bar=config.mask_status_bar,
        status_bar_fraction=config.status_bar_fraction,
        max_workers=max_workers,
    )
    for oid, reason in sorted(failures.items()):
        # Counted in the 'skipped' metric; the reason (which blob, corrupt or missing) goes to the run's log.
        log.warning("memory run %s: observation %s left out: %s", run_id, oid, reason)
    usable = [o for o in observations if o.id in hashes]
    clusters = tuple(
        greedy_dedup(
            [HashedScreen(o.id, o.app, hashes[o.id]) for o in usable],
            threshold=config.similarity_threshold,
            hash_size=config.phash_size,
            per_app=config.per_app,
        )
    )
    gt = {o.id: o.gt_state_id for o in usable}
    quality = dedup_quality(clusters, gt)
    screen_of = {m.observation_id: c.representative_id for c in clusters for m in c.members}
    app_of = {c.representative_id: c.app for c in clusters}
    edges = tuple(build_edges(repo.transitions(run_id, app), screen_of, app_of))
    writes = [
        ScreenWrite(
            app=c.app,
            representative_observation_id=c.representative_id,
            phash=c.phash,
            ordinal=c.ordinal,
            members=tuple((m.observation_id, m.similarity) for m in c.members),
            gt_state_id=_majority(gt.get(m.observation_id) for m in c.members),
        )
        for c in clusters
    ]
    scope = app if config.per_app else None
    ids = repo.replace_screens(run_id, scope, writes, neighbors_from_edges(edges))
    metrics = quality.as_metrics() | {"foreign": float(foreign), "skipped": float(len(failures))}
    RunRepo(store).put_metrics(run_id, STAGE, app if app is not None else ALL_APPS, metrics)
    return DedupOutcome(
        app=app,
        observations=len(usable),
        foreign=foreign,
        skipped=tuple(sorted(failures.items())),
        hashed=hashed,
        clusters=clusters,
        screen_ids=ids,
        edges=edges,
        quality=quality,
    )


def _majority(states: Iterable[str | None]) -> str | None:
    counts = Counter(s for s in states if s is not None)
    return counts.most_common(1)[0][0] if counts else None


def embed_functionalities(store: Store, run_id: str, app: str | None, embedder: Embedder) -> int:
    """Embed every functionality description of the app that has no vector of this model yet."""
    repo = MemoryRepo(store)
    todo = repo.missing_embeddings(run_id, app, embedder.model_name)
    if not todo:
        return 0
    vectors = embedder.embed([f.description for f in todo])
    return repo.put_embeddings(embedder.model_name, {f.id: v for f, v in zip(todo, vectors, strict=True)})


def ensure_app_index(
    store: Store, run_id: str, app: str, model_name: str, *, index_store: IndexStore | None = None
) -> tuple[VectorIndex, bool]:
    """The app's functionality index for ``model_name`` (built only when its content changed)."""
    repo = MemoryRepo(store)
    funcs = repo.functionalities(run_id, app)
    vectors = repo.embeddings(run_id, app, model_name)
    ids = [f.id for f in funcs if f.id in vectors]
    dim = next((len(v) for v in vectors.values()), 0)
    matrix = np.stack([vectors[i] for i in ids]) if ids else np.zeros((0, dim), dtype=np.float32)
    index_store = index_store or IndexStore(store.data_dir)
    return index_store.ensure(run_id, app, ids, matrix, model_name)


def app_graphml(store: Store, run_id: str, app: str) -> str:
    """The app's transition graph as GraphML: screens with their attributes, edges with counts."""
    repo = MemoryRepo(store)
    screens = repo.screens(run_id, app)
    funcs = Counter(f.screen_id for f in repo.functionalities(run_id, app))
    nodes = {
        s.id: {
            "app": s.app,
            "ordinal": s.ordinal,
            "representative_observation_id": s.representative_observation_id,
            "screenshot_sha": s.screenshot_sha,
            "phash": s.phash,
            "member_count": s.member_count,
            "gt_state_id": s.gt_state_id,
            "annotation_status": s.annotation_status,
            "annotated_by": s.annotation_producer.model if s.annotation_producer else None,
            "functionalities": funcs.get(s.id, 0),
        }
        for s in screens
    }
    screen_of = repo.assignment(run_id, app)
    edges = build_edges(repo.transitions(run_id, app), screen_of, {s.id: s.app for s in screens})
    return to_graphml(nodes, edges, graph_id=f"{run_id}:{app}")


def write_app_graphml(store: Store, run_id: str, app: str, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(app_graphml(store, run_id, app), encoding="utf-8")
    tmp.replace(path)
    return path
