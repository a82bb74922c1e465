"""The global environment memory M = (S, N, F) per app: pHash dedup, the transition graph, dedup
quality, embeddings, the per-app index and retrieval (short- and long-term memory).

Modules: ``phash`` (hashes), ``dedup`` (greedy clustering, reference and vectorised), ``quality``
(purity / ARI against ground truth), ``graph`` (neighbors, GraphML), ``embed`` (embedders),
``index`` (persisted hnswlib index), ``retrieval`` (context for synthesis), ``build`` (the
store-backed steps of one shard). The records they share live in ``store.records.memory``.
"""
