"""Screen dedup: the paper's greedy pHash clustering, as a plain loop and as a vectorised equivalent.

The rule (paper, Algorithm 1): screens are taken in first-seen order; a screen joins the FIRST
representative, in creation order, whose similarity ``1 − hamming / bits`` is ≥ the threshold, else
it becomes a new representative. Per app by default (screens of different apps never merge).

``greedy_reference`` is that rule written as two loops over Python ints. ``greedy_dedup`` gives
exactly the same clusters, faster:

* hashes are packed into uint64 words and compared with XOR + popcount, a block of new screens
  against all representatives at once;
* the representatives that already exist when a block starts were all created before any screen of
  the block, so a screen that matches one of them joins the earliest such match; only the screens
  of the block that match none of them are resolved in order among themselves (a short loop over a
  precomputed block × block distance matrix);
* with many representatives, a multi-index hash (pigeonhole) finds candidates: the bits are cut
  into ``m ≥ t + 1`` disjoint chunks (``t`` = the largest hamming distance that still counts as a
  match), and two hashes within distance ``t`` differ in at most ``t`` chunks, so they agree
  exactly on at least one. Candidates that share a chunk are verified with the full distance and
  the earliest verified representative wins. When a block would produce more candidates than a
  brute-force comparison costs, that block is compared brute force; the result is the same.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from openmobile_core.memory.phash import (
    DEFAULT_HASH_SIZE,
    hamming_rows,
    hash_bits,
    hex_to_int,
    pack_words,
    unpack_bits,
)

DEFAULT_THRESHOLD = 0.95
_BLOCK = 1024
_MIN_BLOCK = 32
_BRUTE_WORDS = 1 << 22  # words in one brute-force XOR temporary (32 MiB)
_INDEX_MIN_REPS = 64  # below this many representatives a brute-force pass is cheaper
_MIN_CHUNK_BITS = 8  # smaller chunks collide too often for the index to pay
_MAX_CHUNK_BITS = 62  # a chunk key must fit an int64


@dataclass(frozen=True, slots=True)
class HashedScreen:
    """One input screen: an observation, the app it belongs to, its hex pHash."""

    observation_id: str
    app: str
    phash: str


@dataclass(frozen=True, slots=True)
class ClusterMember:
    observation_id: str
    app: str
    hamming: int
    similarity: float  # to the cluster's representative


@dataclass(frozen=True, slots=True)
class Cluster:
    """One unique screen: its representative (the first-seen member) and every member, in input order."""

    representative_id: str
    app: str  # the representative's app (every member's, unless dedup ran globally)
    phash: str  # the representative's hash
    ordinal: int  # creation order within its group (the app, or everything when global)
    members: tuple[ClusterMember, ...]  # representative first

    @property
    def size(self) -> int:
        return len(self.members)

    @property
    def member_ids(self) -> tuple[str, ...]:
        return tuple(m.observation_id for m in self.members)


def max_distance(threshold: float, nbits: int) -> int:
    """The largest hamming distance ``d`` with ``1 − d / nbits ≥ threshold`` (−1 if none), evaluated
    with the very expression the reference loop uses, so both agree at the boundary."""
    best = -1
    for d in range(nbits + 1):
        if 1.0 - d / nbits >= threshold:
            best = d
        else:
            break
    return best


def assignment(clusters: Iterable[Cluster]) -> dict[str, str]:
    """observation id → representative observation id."""
    return {m.observation_id: c.representative_id for c in clusters for m in c.members}


@dataclass(frozen=True, slots=True)
class Assignment:
    """The clustering as arrays over the input positions: the representative's position, the
    hamming distance to it, and (for representatives) the creation order within the group."""

    rep_pos: np.ndarray
    distance: np.ndarray
    ordinal: np.ndarray


def normalise(items: Iterable[HashedScreen | Sequence[str]]) -> list[HashedScreen]:
    """The input as ``HashedScreen`` records; an observation id may appear only once."""
    out = [item if isinstance(item, HashedScreen) else HashedScreen(*item) for item in items]
    if len({s.observation_id for s in out}) != len(out):
        seen: set[str] = set()
        for screen in out:
            if screen.observation_id in seen:
                raise ValueError(f"observation {screen.observation_id!r} appears twice in the dedup input")
            seen.add(screen.observation_id)
    return out


def build_clusters(screens: Sequence[HashedScreen], assigned: Assignment, nbits: int) -> list[Cluster]:
    """Cluster records from an assignment: clusters in order of their representative's position,
    members in input order (the representative first)."""
    rep_pos = assigned.rep_pos.tolist()
    dist = assigned.distance.tolist()
    ordinal = assigned.ordinal.tolist()
    members: dict[int, list[ClusterMember]] = {}
    for screen, rp, d in zip(screens, rep_pos, dist, strict=True):
        member = ClusterMember(screen.observation_id, screen.app, d, 1.0 - d / nbits)
        bucket = members.get(rp)
        if bucket is None:
            members[rp] = [member]
        else:
            bucket.append(member)
    return [
        Cluster(screens[rp].observation_id, screens[rp].app, screens[rp].phash, ordinal[rp], tuple(ms))
        for rp, ms in sorted(members.items())
    ]


def assign_reference(
    screens: Sequence[HashedScreen], *, threshold: float, hash_size: int, per_app: bool
) -> Assignment:
    """The paper's loop, plainly: each screen against its group's representatives in creation order."""
    nbits = hash_bits(hash_size)
    n = len(screens)
    rep_pos = [0] * n
    dist = [0] * n
    ordinal = [0] * n
    reps: dict[str, list[tuple[int, int]]] = {}
    for pos, screen in enumerate(screens):
        value = hex_to_int(screen.phash, nbits)
        group = reps.setdefault(screen.app if per_app else "", [])
        for rpos, rvalue in group:
            d = (value ^ rvalue).bit_count()
            if 1.0 - d / nbits >= threshold:
                rep_pos[pos], dist[pos] = rpos, d
                break
        else:
            rep_pos[pos], ordinal[pos] = pos, len(group)
            group.append((pos, value))
    return Assignment(
        np.asarray(rep_pos, dtype=np.int64),
        np.asarray(dist, dtype=np.int64),
        np.asarray(ordinal, dtype=np.int64),
    )


def greedy_reference(
    items: Iterable[HashedScreen | Sequence[str]],
    *,
    threshold: float = DEFAULT_THRESHOLD,
    hash_size: int = DEFAULT_HASH_SIZE,
    per_app: bool = True,
) -> list[Cluster]:
    """The paper's greedy clustering as a plain loop (the specification ``greedy_dedup`` must match)."""
    screens = normalise(items)
    assigned = assign_reference(screens, threshold=threshold, hash_size=hash_size, per_app=per_app)
    return build_clusters(screens, assigned, hash_bits(hash_size))


def assign_vectorised(
    screens: Sequence[HashedScreen],
    *,
    threshold: float,
    hash_size: int,
    per_app: bool,
    index: bool | None = None,
    block_size: int = _BLOCK,
) -> Assignment:
    """``assign_reference``'s result, vectorised (see the module doc)."""
    if block_size < 1:
        raise ValueError("block_size must be positive")
    nbits = hash_bits(hash_size)
    t = max_distance(threshold, nbits)
    n = len(screens)
    rep_pos = np.zeros(n, dtype=np.int64)
    dist = np.zeros(n, dtype=np.int64)
    ordinal = np.zeros(n, dtype=np.int64)
    if n == 0:
        return Assignment(rep_pos, dist, ordinal)
    # Identical hashes in a group always get the same representative (the same comparisons against
    # a list that only grows at its end), so only distinct (group, hash) pairs are clustered.
    unique_of: dict[tuple[str, str], int] = {}
    u_hex: list[str] = []
    u_first: list[int] = []
    group_members: dict[str, list[int]] = {}
    inverse = [0] * n
    for pos, screen in enumerate(screens):
        group = screen.app if per_app else ""
        key = (group, screen.phash)
        j = unique_of.get(key)
        if j is None:
            j = unique_of[key] = len(u_hex)
            u_hex.append(screen.phash)
            u_first.append(pos)
            group_members.setdefault(group, []).append(j)
        inverse[pos] = j
    words = pack_words(u_hex, nbits)
    chunks = _chunk_bounds(nbits, t)
    keys = (
        _chunk_keys(unpack_bits(u_hex, nbits), chunks) if index is not False and chunks is not None else None
    )
    u_rep = np.zeros(len(u_hex), dtype=np.int64)  # unique id of the representative
    u_dist = np.zeros(len(u_hex), dtype=np.int64)
    first = np.asarray(u_first, dtype=np.int64)
    for members in group_members.values():
        ids = np.asarray(members, dtype=np.int64)
        rep_of, d, reps = _assign_group(
            words[ids], keys[ids] if keys is not None else None, t, block_size, forced=index is True
        )
        u_rep[ids] = ids[reps[rep_of]]
        u_dist[ids] = d
        ordinal[first[ids[reps]]] = np.arange(len(reps))
    inv = np.asarray(inverse, dtype=np.int64)
    rep_pos = first[u_rep[inv]]
    dist = u_dist[inv]
    return Assignment(rep_pos, dist, ordinal)


def greedy_dedup(
    items: Iterable[HashedScreen | Sequence[str]],
    *,
    threshold: float = DEFAULT_THRESHOLD,
    hash_size: int = DEFAULT_HASH_SIZE,
    per_app: bool = True,
    index: bool | None = None,
    block_size: int = _BLOCK,
) -> list[Cluster]:
    """Exactly ``greedy_reference``'s clusters, vectorised. ``index``: ``None`` uses the chunk index
    when it pays (enough representatives, few candidates), ``True`` whenever it applies (chunks of
    at least 8 bits), ``False`` never."""
    screens = normalise(items)
    assigned = assign_vectorised(
        screens, threshold=threshold, hash_size=hash_size, per_app=per_app, index=index, block_size=block_size
    )
    return build_clusters(screens, assigned, hash_bits(hash_size))


# --- the vectorised core ---------------------------------------------------------------------------------


def _assign_group(
    words: np.ndarray, keys: np.ndarray | None, t: int, block: int, *, forced: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For one group of distinct hashes in first-seen order: the creation index of each one's
    representative, the distance to it, and the representatives' local indices in creation order."""
    n, nwords = words.shape
    rep_of = np.zeros(n, dtype=np.int64)
    dist = np.zeros(n, dtype=np.int64)
    rep_local = np.zeros(n, dtype=np.int64)
    rep_words = np.zeros((min(n, 1024), nwords), dtype=np.uint64)
    n_reps = 0
    chunk_index = _ChunkIndex(keys.shape[1]) if keys is not None else None
    start = 0
    while start < n:
        # Blocks grow with the representatives: early on most screens are new and the block's own
        # pairwise pass dominates, later most match an existing representative.
        stop = min(n, start + min(block, max(_MIN_BLOCK, n_reps)))
        q = words[start:stop]
        found = np.full(stop - start, -1, dtype=np.int64)
        found_d = np.zeros(stop - start, dtype=np.int64)
        if n_reps:
            done = False
            if chunk_index is not None and keys is not None and (forced or n_reps >= _INDEX_MIN_REPS):
                done = chunk_index.match(
                    q, keys[start:stop], rep_words[:n_reps], t, found, found_d, forced=forced
                )
            if not done:
                _brute_match(q, rep_words[:n_reps], t, found, found_d)
        pending = np.flatnonzero(found < 0)
        if pending.size:
            is_rep, first_rep, d_rep = _greedy_within(q[pending], t)
            order = np.cumsum(is_rep) - 1  # creation order among the block's new representatives
            found[pending] = n_reps + np.where(is_rep, order, order[np.maximum(first_rep, 0)])
            found_d[pending] = np.where(is_rep, 0, d_rep)
            new_local = pending[is_rep]
        else:
            new_local = pending
        rep_of[start:stop] = found
        dist[start:stop] = found_d
        count = int(new_local.size)
        if count:
            if n_reps + count > rep_words.shape[0]:
                grown = np.zeros((max(2 * rep_words.shape[0], n_reps + count), nwords), dtype=np.uint64)
                grown[:n_reps] = rep_words[:n_reps]
                rep_words = grown
            rep_words[n_reps : n_reps + count] = q[new_local]
            rep_local[n_reps : n_reps + count] = start + new_local
            if chunk_index is not None and keys is not None:
                chunk_index.add(keys[start + new_local], np.arange(n_reps, n_reps + count))
            n_reps += count
        start = stop
    return rep_of, dist, rep_local[:n_reps]


def _greedy_within(q: np.ndarray, t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The greedy rule among ``q`` alone (in order): which become representatives, and for the others
    the index of the first representative within ``t`` and the distance to it.

    Decided in rounds over the block's pairwise matrix: a screen whose earlier neighbours are all
    non-representatives is a representative; one with a representative earlier neighbour is not.
    The earliest undecided screen is always decided, so the rounds end (usually after two or three)."""
    p = q.shape[0]
    d = hamming_rows(q[:, None, :], q[None, :, :])
    earlier = np.tril(d <= t, -1)
    is_rep = ~earlier.any(axis=1)
    is_non = np.zeros(p, dtype=bool)
    undecided = ~is_rep
    while undecided.any():
        newly_non = undecided & (earlier & is_rep[None, :]).any(axis=1)
        is_non |= newly_non
        undecided &= ~newly_non
        newly_rep = undecided & ~(earlier & ~is_non[None, :]).any(axis=1)
        is_rep |= newly_rep
        undecided &= ~newly_rep
    hits = earlier & is_rep[None, :]
    first = np.where(is_rep, -1, hits.argmax(axis=1))
    d_first = d[np.arange(p), np.maximum(first, 0)]
    return is_rep, first, d_first


def _brute_match(q: np.ndarray, reps: np.ndarray, t: int, found: np.ndarray, found_d: np.ndarray) -> None:
    """Earliest representative within ``t`` for every query (−1 stays where there is none)."""
    nwords = q.shape[1]
    step = max(1, _BRUTE_WORDS // max(1, q.shape[0] * nwords))
    for r0 in range(0, reps.shape[0], step):
        pending = np.flatnonzero(found < 0)
        if not pending.size:
            return
        d = hamming_rows(q[pending][:, None, :], reps[None, r0 : r0 + step, :])
        ok = d <= t
        has = ok.any(axis=1)
        if has.any():
            first = ok[has].argmax(axis=1)
            rows = pending[has]
            found[rows] = r0 + first
            found_d[rows] = d[has, first]


def _chunk_bounds(nbits: int, t: int) -> np.ndarray | None:
    """Bit offsets of ``m ≥ t + 1`` near-equal chunks, or None when the index cannot help."""
    if t < 0:
        return None
    m = max(t + 1, -(-nbits // _MAX_CHUNK_BITS))
    if m > nbits or nbits // m < _MIN_CHUNK_BITS:
        return None
    return np.linspace(0, nbits, m + 1).round().astype(np.int64)


def _chunk_keys(bits: np.ndarray, bounds: np.ndarray | None) -> np.ndarray:
    assert bounds is not None
    keys = np.zeros((bits.shape[0], len(bounds) - 1), dtype=np.int64)
    for c in range(len(bounds) - 1):
        s, e = int(bounds[c]), int(bounds[c + 1])
        weights = np.left_shift(np.int64(1), np.arange(e - s - 1, -1, -1, dtype=np.int64))
        keys[:, c] = bits[:, s:e].astype(np.int64) @ weights
    return keys


class _ChunkIndex:
    """Per chunk, the representatives' chunk values sorted (with their creation indices)."""

    def __init__(self, m: int) -> None:
        self.sorted_keys = [np.zeros(0, dtype=np.int64) for _ in range(m)]
        self.rep_ids = [np.zeros(0, dtype=np.int64) for _ in range(m)]

    def add(self, keys: np.ndarray, ids: np.ndarray) -> None:
        for c in range(keys.shape[1]):
            order = np.argsort(keys[:, c], kind="stable")
            new_keys, new_ids = keys[order, c], ids[order]
            at = np.searchsorted(self.sorted_keys[c], new_keys, side="right")
            self.sorted_keys[c] = np.insert(self.sorted_keys[c], at, new_keys)
            self.rep_ids[c] = np.insert(self.rep_ids[c], at, new_ids)

    def match(
        self,
        q: np.ndarray,
        q_keys: np.ndarray,
        reps: np.ndarray,
        t: int,
        found: np.ndarray,
        found_d: np.ndarray,
        *,
        forced: bool = False,
    ) -> bool:
        """Fill ``found``/``found_d`` like ``_brute_match``; False (nothing done) when the candidates
        would cost more than comparing brute force (unless ``forced``)."""
        b = q.shape[0]
        spans = []
        total = 0
        for c, sk in enumerate(self.sorted_keys):
            lo = np.searchsorted(sk, q_keys[:, c], side="left")
            hi = np.searchsorted(sk, q_keys[:, c], side="right")
            spans.append((lo, hi - lo))
            total += int((hi - lo).sum())
        if not forced and total * 3 > b * reps.shape[0]:
            return False
        if total == 0:
            return True
        q_idx_parts, r_parts = [], []
        for c, (lo, cnt) in enumerate(spans):
            k = int(cnt.sum())
            if not k:
                continue
            q_idx = np.repeat(np.arange(b), cnt)
            offsets = np.arange(k) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            q_idx_parts.append(q_idx)
            r_parts.append(self.rep_ids[c][np.repeat(lo, cnt) + offsets])
        q_idx = np.concatenate(q_idx_parts)
        r_idx = np.concatenate(r_parts)
        d = hamming_rows(q[q_idx], reps[r_idx])
        ok = d <= t
        if not ok.any():
            return True
        best = np.full(b, np.iinfo(np.int64).max, dtype=np.int64)
        np.minimum.at(best, q_idx[ok], r_idx[ok])
        rows = np.flatnonzero(best != np.iinfo(np.int64).max)
        found[rows] = best[rows]
        found_d[rows] = hamming_rows(q[rows], reps[best[rows]])
        return True
