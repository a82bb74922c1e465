"""Dedup quality: purity, ARI (against known values and scikit-learn when present), the report."""

from __future__ import annotations

import random

import pytest

from openmobile_core.memory.dedup import Cluster, ClusterMember
from openmobile_core.memory.quality import adjusted_rand_index, dedup_quality, purity


def test_ari_of_identical_partitions_is_one_whatever_the_labels():
    truth = ["a", "a", "b", "b", "c"]
    assert adjusted_rand_index(truth, truth) == 1.0
    assert adjusted_rand_index(truth, [7, 7, 3, 3, 9]) == 1.0


@pytest.mark.parametrize(
    "truth, pred, expected",
    [
        ([0, 0, 1, 1], [0, 0, 1, 2], 4 / 7),  # scikit-learn's documented 0.57
        ([0, 0, 1, 2], [0, 0, 1, 1], 4 / 7),
        ([0, 0, 1, 1], [0, 1, 0, 1], -0.5),
        ([0, 0, 0, 0], [0, 1, 2, 3], 0.0),
        ([0, 0, 0, 0], [1, 1, 1, 1], 1.0),  # both one cluster: the conventional perfect match
        ([0, 1, 2, 3], [3, 2, 1, 0], 1.0),  # both all singletons
        ([], [], 1.0),
    ],
)
def test_ari_known_values(truth, pred, expected):
    assert adjusted_rand_index(truth, pred) == pytest.approx(expected)


def test_ari_agrees_with_scikit_learn():
    sklearn_metrics = pytest.importorskip("sklearn.metrics")
    rng = random.Random(3)
    for _ in range(30):
        n = rng.randint(2, 60)
        truth = [rng.randrange(rng.randint(1, 6)) for _ in range(n)]
        pred = [rng.randrange(rng.randint(1, 8)) for _ in range(n)]
        assert adjusted_rand_index(truth, pred) == pytest.approx(
            sklearn_metrics.adjusted_rand_score(truth, pred), abs=1e-12
        )


def test_purity_is_pooled_over_members():
    assert purity(["a", "a", "b", "b", "b"], [1, 1, 1, 2, 2]) == pytest.approx(4 / 5)
    assert purity([], []) == 1.0
    with pytest.raises(ValueError):
        purity(["a"], [1, 2])


def _cluster(rep: str, members: list[str], app: str = "x") -> Cluster:
    return Cluster(rep, app, "0" * 64, 0, tuple(ClusterMember(m, app, 0, 1.0) for m in members))


def test_dedup_quality_reports_merges_splits_and_unlabelled():
    clusters = [
        _cluster("o1", ["o1", "o2", "o3"]),  # two of A, one of B: a merge
        _cluster("o4", ["o4", "o5"]),  # B again: B is split over two clusters
        _cluster("o6", ["o6"]),  # no ground truth
    ]
    gt = {"o1": "A", "o2": "A", "o3": "B", "o4": "B", "o5": "B", "o6": None}
    q = dedup_quality(clusters, gt)
    assert (q.observations, q.unlabelled, q.clusters, q.true_states) == (5, 1, 2, 2)
    assert q.purity == pytest.approx(4 / 5)
    assert q.ari == pytest.approx(adjusted_rand_index(["A", "A", "B", "B", "B"], [1, 1, 1, 2, 2]))
    assert [(m.representative_id, m.states) for m in q.merged] == [("o1", (("A", 2), ("B", 1)))]
    assert q.split_states == (("B", 2),)
    assert q.as_metrics()["purity"] == q.purity


def test_same_state_id_in_two_apps_is_two_true_states():
    clusters = [_cluster("o1", ["o1", "o2"], app="x")]
    clusters.append(Cluster("o3", "y", "0" * 64, 0, (ClusterMember("o3", "y", 0, 1.0),)))
    q = dedup_quality(clusters, {"o1": "home", "o2": "home", "o3": "home"})
    assert q.true_states == 2 and q.purity == 1.0 and q.ari == 1.0
