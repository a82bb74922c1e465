"""Embedding throughput (ours vs raw sentence-transformers) and index query time (hnswlib vs brute force).

1. Functionality descriptions of the simulated phone's catalog, repeated the way annotations repeat
   across screens (the same "Navigate up" on every screen): our ``SentenceTransformerEmbedder``
   (embeds each distinct text once) against ``SentenceTransformer.encode`` on the full list, same
   model, batch size and device; and on distinct texts only, where the two should be level.
2. Per-app index: ``VectorIndex.query`` on a persisted hnswlib index against exact brute force
   (one matrix product + argpartition) at several index sizes, k = 30, with recall@30.

    HF_HUB_OFFLINE=1 .venv/bin/python benchmarks/bench_embed.py
"""

from __future__ import annotations

import argparse
import random
import tempfile
import time
from pathlib import Path

import numpy as np

from openmobile_core.memory.embed import SentenceTransformerEmbedder, normalise
from openmobile_core.memory.index import IndexStore, VectorIndex
from openmobile_core.sim.catalog import catalog


def _texts(n: int, seed: int = 0) -> tuple[list[str], list[str]]:
    descriptions = sorted(
        {f["description"] for a in catalog()["apps"] for t in a["templates"] for f in t["functionalities"]}
    )
    rng = random.Random(seed)
    # Annotations repeat: weight a few common features (navigation, search) heavily.
    weights = [1.0 / (i + 1) ** 0.7 for i in range(len(descriptions))]
    rng.shuffle(weights)
    return rng.choices(descriptions, weights=weights, k=n), descriptions


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_embedding(n: int, batch_size: int, repeats: int) -> None:
    texts, distinct = _texts(n)
    ours = SentenceTransformerEmbedder(batch_size=batch_size)
    raw = ours.model  # the very same SentenceTransformer object: only the wrapper differs
    ours.embed(["warm up"])

    def raw_encode(items: list[str]) -> np.ndarray:
        return raw.encode(items, batch_size=batch_size, normalize_embeddings=True, convert_to_numpy=True)

    a, b = ours.embed(texts), raw_encode(texts)
    assert np.allclose(a, b, atol=1e-4), "same model, same vectors"
    n_unique = len(set(texts))
    print(f"embedding: {n} descriptions ({n_unique} distinct), all-MiniLM-L6-v2 on cpu, batch {batch_size}")
    for label, items in (("annotation-like (repeats)", texts), ("distinct texts only", distinct)):
        t_ours = _best(lambda items=items: ours.embed(items), repeats)
        t_raw = _best(lambda items=items: raw_encode(items), repeats)
        print(
            f"  {label:<26} ours {len(items) / t_ours:8.0f} texts/s   raw sentence-transformers "
            f"{len(items) / t_raw:8.0f} texts/s   ratio {t_raw / t_ours:5.2f}x"
        )


def bench_index(sizes: list[int], dim: int, k: int, queries: int) -> None:
    rng = np.random.default_rng(0)
    print(f"index: {queries} queries, k={k}, dim={dim}, clustered unit vectors")
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            centres = normalise(rng.normal(size=(max(8, n // 50), dim)))
            vectors = normalise(
                centres[rng.integers(len(centres), size=n)] + 0.3 * rng.normal(size=(n, dim)) / dim**0.5
            )
            ids = [f"f{i}" for i in range(n)]
            q = normalise(
                vectors[rng.integers(n, size=queries)] + 0.1 * rng.normal(size=(queries, dim)) / dim**0.5
            )
            store = IndexStore(Path(tmp), brute_force_max=0)
            t0 = time.perf_counter()
            store.ensure("bench", f"app{n}", ids, vectors, "m")
            t_build = time.perf_counter() - t0
            hnsw = store.load("bench", f"app{n}")
            assert hnsw is not None
            exact = VectorIndex(ids, "m", dim, "x", vectors=vectors)
            t_hnsw = _best(lambda hnsw=hnsw, q=q: hnsw.query(q, k), 3)
            t_exact = _best(lambda exact=exact, q=q: exact.query(q, k), 3)
            got, want = hnsw.query(q, k), exact.query(q, k)
            recall = np.mean(
                [len({h for h, _ in g} & {h for h, _ in w}) / k for g, w in zip(got, want, strict=True)]
            )
            print(
                f"  n={n:>7}  build {t_build:6.2f}s  hnsw {1e3 * t_hnsw / queries:7.3f} ms/query  "
                f"brute force {1e3 * t_exact / queries:7.3f} ms/query  speed-up {t_exact / t_hnsw:6.1f}x  "
                f"recall@{k} {recall:.3f}"
            )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--texts", type=int, default=2000)
    parser.add_argument("--batch-size", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--index-sizes", type=int, nargs="+", default=[500, 5_000, 50_000])
    parser.add_argument("--queries", type=int, default=200)
    args = parser.parse_args()
    bench_embedding(args.texts, args.batch_size, args.repeats)
    bench_index(args.index_sizes, 384, 30, args.queries)


if __name__ == "__main__":
    main()
