"""Screen dedup: the vectorised greedy gives exactly the plain loop's clusters, and the rule itself."""

from __future__ import annotations

import itertools
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from openmobile_core.memory.dedup import (
    Cluster,
    HashedScreen,
    assignment,
    greedy_dedup,
    greedy_reference,
    max_distance,
)
from openmobile_core.memory.phash import hex_digits


def _hex(value: int, nbits: int) -> str:
    return f"{value:0{hex_digits(nbits)}x}"


def _flip(value: int, bits: list[int]) -> int:
    for b in bits:
        value ^= 1 << b
    return value


@st.composite
def screen_sets(draw):
    """Near-duplicate clusters: a few base hashes per app, each screen a base with k bits flipped
    (k spans both sides of the threshold), plus fully random screens."""
    hash_size = draw(st.sampled_from([16, 16, 16, 8, 5]))
    nbits = hash_size * hash_size
    apps = [f"app{i}" for i in range(draw(st.integers(1, 3)))]
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    n_bases = draw(st.integers(1, 8))
    bases = [rng.getrandbits(nbits) for _ in range(n_bases)]
    # Bases close to each other too, so that a screen can match several representatives.
    if draw(st.booleans()):
        bases += [
            _flip(bases[0], rng.sample(range(nbits), rng.randint(1, max(1, nbits // 16)))) for _ in range(3)
        ]
    n = draw(st.integers(0, 120))
    items = []
    for i in range(n):
        app = rng.choice(apps)
        if rng.random() < 0.1:
            value = rng.getrandbits(nbits)
        else:
            value = _flip(rng.choice(bases), rng.sample(range(nbits), rng.randint(0, max(1, nbits // 12))))
        items.append(HashedScreen(f"o{i}", app, _hex(value, nbits)))
    threshold = draw(st.sampled_from([0.95, 0.95, 0.9, 0.97, 0.99, 1.0, 0.8, 0.5]))
    return items, hash_size, threshold


@settings(max_examples=150, deadline=None)
@given(
    data=screen_sets(),
    per_app=st.booleans(),
    index=st.sampled_from([None, True, False]),
    block=st.sampled_from([1, 3, 7, 64, 512]),
)
def test_vectorised_equals_reference(data, per_app, index, block):
    items, hash_size, threshold = data
    expected = greedy_reference(items, threshold=threshold, hash_size=hash_size, per_app=per_app)
    got = greedy_dedup(
        items, threshold=threshold, hash_size=hash_size, per_app=per_app, index=index, block_size=block
    )
    assert got == expected


def test_vectorised_equals_reference_with_many_representatives():
    """Enough representatives for the automatic choice to use the chunk index."""
    rng = random.Random(7)
    bases = {(a, s): rng.getrandbits(256) for a in ("x", "y") for s in range(400)}
    items = []
    for i in range(4000):
        key = (rng.choice("xy"), rng.randrange(400))
        value = _flip(bases[key], rng.sample(range(256), rng.choice([0, 1, 3, 6, 9, 12, 13, 20])))
        items.append((f"o{i}", key[0], _hex(value, 256)))
    expected = greedy_reference(items)
    assert greedy_dedup(items) == expected
    assert greedy_dedup(items, index=False) == expected
    assert sum(c.size for c in expected) == 4000 and len(expected) > 600


def test_threshold_boundary_is_inclusive():
    assert max_distance(0.95, 256) == 12
    base = 0
    items = [
        ("rep", "a", _hex(base, 256)),
        ("d12", "a", _hex(_flip(base, list(range(12))), 256)),
        ("d13", "a", _hex(_flip(base, list(range(100, 113))), 256)),
    ]
    for fn in (greedy_reference, greedy_dedup):
        clusters = fn(items)
        assert [c.member_ids for c in clusters] == [("rep", "d12"), ("d13",)]
        assert clusters[0].members[1].similarity == pytest.approx(1 - 12 / 256)
        assert clusters[0].members[1].hamming == 12


def test_joins_the_first_representative_not_the_closest():
    a = 0
    b = _flip(a, list(range(20)))  # 20 bits from a: its own representative
    probe = _flip(a, list(range(10, 20)))  # 10 from a and 10 from b; b would be no closer, a is first
    closer_to_b = _flip(b, [0, 1])  # 18 from a, 2 from b
    items = [
        ("a", "x", _hex(a, 256)),
        ("b", "x", _hex(b, 256)),
        ("p", "x", _hex(probe, 256)),
        ("q", "x", _hex(closer_to_b, 256)),
    ]
    for fn in (greedy_reference, greedy_dedup):
        got = {c.representative_id: c.member_ids for c in fn(items)}
        assert got == {"a": ("a", "p"), "b": ("b", "q")}


def test_per_app_never_merges_apps_but_global_does():
    same = _hex(12345, 256)
    items = [("o1", "a", same), ("o2", "b", same), ("o3", "a", same)]
    per_app = greedy_dedup(items)
    assert [(c.app, c.member_ids, c.ordinal) for c in per_app] == [("a", ("o1", "o3"), 0), ("b", ("o2",), 0)]
    merged = greedy_dedup(items, per_app=False)
    assert [c.member_ids for c in merged] == [("o1", "o2", "o3")]
    assert assignment(merged) == {"o1": "o1", "o2": "o1", "o3": "o1"}


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="twice"):
        greedy_dedup([("o1", "a", "00"), ("o1", "a", "00")])
    with pytest.raises(ValueError):
        greedy_dedup([("o1", "a", "zz" * 32)])
    with pytest.raises(ValueError):
        greedy_dedup([("o1", "a", "f" * 65)])
    with pytest.raises(ValueError, match="more than 25 bits"):
        greedy_dedup([("o1", "a", "f" * 7)], hash_size=5)
    assert greedy_dedup([]) == [] == greedy_reference([])


def test_clusters_are_frozen_records():
    (cluster,) = greedy_dedup([("o1", "a", "0" * 64)])
    assert isinstance(cluster, Cluster)
    with pytest.raises(AttributeError):
        cluster.app = "b"  # type: ignore[misc]


@pytest.mark.parametrize("hash_size, threshold", [(16, 0.95), (16, 1.0), (8, 0.95), (5, 0.9), (16, 0.97)])
def test_chunk_index_finds_matches_that_share_a_single_chunk(hash_size, threshold):
    """The pigeonhole worst case: distance exactly t, one differing bit in every chunk but one.
    The differing bits sit right next to the clean chunk's edges (where an off-by-one in slicing
    the chunks would show), or anywhere in their chunk."""
    from openmobile_core.memory.dedup import _chunk_bounds

    nbits = hash_size * hash_size
    t = max_distance(threshold, nbits)
    bounds = _chunk_bounds(nbits, t)
    assert bounds is not None and len(bounds) - 1 >= t + 1
    chunks = [(int(a), int(b)) for a, b in itertools.pairwise(bounds)]
    rng = random.Random(hash_size)
    base = rng.getrandbits(nbits)
    for clean in range(len(chunks)):
        for placement in ("edge", "random"):
            others = [c for c in range(len(chunks)) if c != clean][:t]
            flips = []
            for c in others:
                lo, hi = chunks[c]
                if placement == "edge":
                    flips.append(lo if c > clean else hi - 1)  # the bit nearest the clean chunk
                else:
                    flips.append(rng.randrange(lo, hi))
            # bit i counts from the most significant end, as in the hex string
            probe = _flip(base, [nbits - 1 - b for b in flips])
            items = [("rep", "a", _hex(base, nbits)), ("probe", "a", _hex(probe, nbits))]
            got = greedy_dedup(items, threshold=threshold, hash_size=hash_size, index=True, block_size=1)
            assert [c.member_ids for c in got] == [("rep", "probe")], (clean, placement, flips)
            assert got[0].members[1].hamming == len(flips) <= t
