"""Dedup quality against ground truth: purity, cluster vs true-state counts, adjusted Rand index.

Ground truth is the simulator's ``gt_state_id`` per observation (a side channel, never in the pixels
or the XML). Observations without one are left out of every metric and counted as ``unlabelled``.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from math import comb

from openmobile_core.memory.dedup import Cluster


@dataclass(frozen=True, slots=True)
class MergedCluster:
    """A cluster whose members come from more than one true state (a dedup error)."""

    representative_id: str
    app: str
    states: tuple[tuple[str, int], ...]  # (gt state id, members), most members first


@dataclass(frozen=True, slots=True)
class DedupQuality:
    observations: int  # labelled observations measured
    unlabelled: int
    clusters: int  # clusters with at least one labelled member
    true_states: int
    purity: float
    ari: float
    merged: tuple[MergedCluster, ...]
    split_states: tuple[tuple[str, int], ...]  # (gt state id, clusters it spreads over) when > 1

    def as_metrics(self) -> dict[str, float]:
        """The numbers to store with the run (``metrics`` table)."""
        return {
            "observations": float(self.observations),
            "unlabelled": float(self.unlabelled),
            "clusters": float(self.clusters),
            "true_states": float(self.true_states),
            "purity": self.purity,
            "ari": self.ari,
            "merged_clusters": float(len(self.merged)),
        }


def purity(labels_true: Sequence[Hashable], labels_pred: Sequence[Hashable]) -> float:
    """Share of items whose true label is the majority true label of their predicted cluster (pooled)."""
    _check_lengths(labels_true, labels_pred)
    if not labels_true:
        return 1.0
    by_cluster: dict[Hashable, Counter[Hashable]] = {}
    for t, p in zip(labels_true, labels_pred, strict=True):
        by_cluster.setdefault(p, Counter())[t] += 1
    majority = sum(c.most_common(1)[0][1] for c in by_cluster.values())
    return majority / len(labels_true)


def adjusted_rand_index(labels_true: Sequence[Hashable], labels_pred: Sequence[Hashable]) -> float:
    """Hubert & Arabie's adjusted Rand index, exact integer combinatorics.

    Degenerate cases follow the usual convention (scikit-learn's): when the two partitions are both
    one cluster, or both all singletons (or empty), the index is 1.0."""
    _check_lengths(labels_true, labels_pred)
    n = len(labels_true)
    classes = Counter(labels_true)
    clusters = Counter(labels_pred)
    if n == 0 or len(classes) == len(clusters) == 1 or len(classes) == len(clusters) == n:
        return 1.0
    pairs = Counter(zip(labels_true, labels_pred, strict=True))
    index = sum(comb(v, 2) for v in pairs.values())
    sum_a = sum(comb(v, 2) for v in classes.values())
    sum_b = sum(comb(v, 2) for v in clusters.values())
    total = comb(n, 2)
    # ARI = (index − expected) / (max − expected) with expected = sum_a·sum_b / total; multiplied
    # through by 2·total to stay in integers until the final division.
    numerator = 2 * (total * index - sum_a * sum_b)
    denominator = total * (sum_a + sum_b) - 2 * sum_a * sum_b
    if denominator == 0:
        return 1.0
    return numerator / denominator


def dedup_quality(clusters: Iterable[Cluster], gt_state: Mapping[str, str | None]) -> DedupQuality:
    """Pooled quality of ``clusters`` against ``gt_state`` (observation id → true state id)."""
    labels_true: list[str] = []
    labels_pred: list[str] = []
    unlabelled = 0
    merged: list[MergedCluster] = []
    state_clusters: dict[str, set[str]] = {}
    for cluster in clusters:
        counts: Counter[str] = Counter()
        for member in cluster.members:
            state = gt_state.get(member.observation_id)
            if state is None:
                unlabelled += 1
                continue
            # In global mode a cluster may span apps; a true state is only ever within one app.
            key = f"{member.app}\x00{state}"
            counts[key] += 1
            labels_true.append(key)
            labels_pred.append(cluster.representative_id)
            state_clusters.setdefault(key, set()).add(cluster.representative_id)
        if len(counts) > 1:
            merged.append(
                MergedCluster(
                    cluster.representative_id,
                    cluster.app,
                    tuple((k.split("\x00", 1)[1], v) for k, v in counts.most_common()),
                )
            )
    split = sorted(
        ((k.split("\x00", 1)[1], len(v)) for k, v in state_clusters.items() if len(v) > 1),
        key=lambda kv: (-kv[1], kv[0]),
    )
    return DedupQuality(
        observations=len(labels_true),
        unlabelled=unlabelled,
        clusters=len(set(labels_pred)),
        true_states=len(set(labels_true)),
        purity=purity(labels_true, labels_pred),
        ari=adjusted_rand_index(labels_true, labels_pred),
        merged=tuple(merged),
        split_states=tuple(split),
    )


def _check_lengths(a: Sequence[Hashable], b: Sequence[Hashable]) -> None:
    if len(a) != len(b):
        raise ValueError(f"label sequences differ in length: {len(a)} vs {len(b)}")
