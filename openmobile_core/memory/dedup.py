"""Screen dedup: the paper's greedy pHash clustering, as a plain loop and as a vectorised equivalent.

Over 400 lines on purpose: the reference loop and the fast path it is tested against stay side by side.

The rule (paper, Algorithm 1): screens are taken in first-seen order; a screen joins the FIRST
representative, in creation order, whose similarity ``1 − hamming / bits`` is ≥ the threshold, else
it becomes a new representative. Per app by default (screens of different apps never merge).

``greedy_reference`` is that rule written as two loops over Python ints. ``greedy_dedup`` gives
exactly the same clusters (a property test checks it), faster:

* identical hashes of a group always end in the same cluster (each compares against a list of
  representatives that only grows at its end), so only distinct (group, hash) rows are clustered;
* hashes are packed into uint64 words and compared with XOR + popcount, a block of screens at once;
* the representatives that exist when a block starts were all created before any screen of the
  block, so a screen that matches one of them joins the earliest such match. The screens of the
  block that match none are resolved among themselves on their pairwise matrix, in rounds: a screen
  whose earlier neighbours are all non-representatives is a representative, one with an earlier
  representative neighbour is not (the earliest undecided screen is always decided);
* candidates among many representatives come from a multi-index hash (pigeonhole): the bits are cut
  into ``m ≥ t + 1`` disjoint chunks (``t`` = the largest hamming distance that still counts as a
  match), and two hashes within distance ``t`` differ in at most ``t`` chunks, so they agree
  exactly on at least one. Keys carry the chunk number and the group, so one sorted array serves
  every app. Candidates are verified with the full distance and the earliest verified
  representative wins. A block whose candidates would cost more than a brute-force comparison is
  compared brute force (with a group mask); the result is the same.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from openmobile_core.memory.phash import DEFAULT_HASH_SIZE, hamming_rows, hash_bits, hex_to_int, pack_words

DEFAULT_THRESHOLD = 0.95
_BLOCK = 1024
_MIN_BLOCK = 32
_BRUTE_WORDS = 1 << 22  # words in one brute-force XOR temporary (32 MiB)
_INDEX_MIN_REPS = 64  # below this many representatives a brute-force pass is cheaper
_MIN_CHUNK_BITS = 8  # smaller chunks collide too often for the index to pay
_MAX_CHUNK_BITS = 24  # chunk bits in a key (with the chunk number and the group: one int64)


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
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Assignment(empty, empty, empty)
    words = pack_words([s.phash for s in screens], nbits)
    if per_app:
        apps = [s.app for s in screens]
        code_of = {app: i for i, app in enumerate(dict.fromkeys(apps))}
        groups = np.fromiter(map(code_of.__getitem__, apps), dtype=np.int64, count=n)
    else:
        groups = np.zeros(n, dtype=np.int64)
    # Identical hashes in a group always get the same representative (the same comparisons against
    # a list that only grows at its end), so only distinct (group, hash) rows are clustered.
    rows = np.empty((n, words.shape[1] + 1), dtype=np.uint64)
    rows[:, 0] = groups
    rows[:, 1:] = words
    _, first, inverse = np.unique(
        rows.view(np.dtype((np.void, rows.shape[1] * 8))).ravel(), return_index=True, return_inverse=True
    )
    order = np.argsort(first, kind="stable")
    u_pos = first[order]  # positions of the distinct rows, first seen first
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    u_of = rank[inverse.ravel()]
    u_words, u_groups = words[u_pos], groups[u_pos]
    keys = None
    if index is not False:
        keys = _chunk_keys(u_words, u_groups, nbits, t)
    rep_of, u_dist, reps = _assign_all(u_words, u_groups, keys, t, block_size, forced=index is True)
    # ordinal: creation order of a representative within its group
    rep_groups = u_groups[reps]
    by_group = np.argsort(rep_groups, kind="stable")
    sorted_groups = rep_groups[by_group]
    starts = np.searchsorted(sorted_groups, sorted_groups, side="left")
    rep_ordinal = np.empty(reps.size, dtype=np.int64)
    rep_ordinal[by_group] = np.arange(reps.size) - starts
    ordinal = np.zeros(n, dtype=np.int64)
    ordinal[u_pos[reps]] = rep_ordinal
    return Assignment(u_pos[reps[rep_of[u_of]]], u_dist[u_of], ordinal)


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


def _assign_all(
    words: np.ndarray, groups: np.ndarray, keys: np.ndarray | None, t: int, block: int, *, forced: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For distinct hashes in first-seen order: the creation index of each one's representative,
    the distance to it, and the representatives' indices in creation order. Only hashes of the
    same group are ever compared (group-qualified chunk keys, or a group mask)."""
    n, nwords = words.shape
    rep_of = np.zeros(n, dtype=np.int64)
    dist = np.zeros(n, dtype=np.int64)
    rep_index = np.zeros(n, dtype=np.int64)
    rep_words = np.zeros((n, nwords), dtype=np.uint64)
    rep_groups = np.zeros(n, dtype=np.int64)
    n_reps = 0
    chunk_index = _ChunkIndex() if keys is not None else None
    start = 0
    while start < n:
        # Blocks grow with the representatives: early on most screens are new and the block's own
        # pairwise pass dominates, later most match an existing representative.
        stop = min(n, start + min(block, max(_MIN_BLOCK, n_reps)))
        q, qg = words[start:stop], groups[start:stop]
        found = np.full(stop - start, -1, dtype=np.int64)
        found_d = np.zeros(stop - start, dtype=np.int64)
        if n_reps:
            done = False
            if chunk_index is not None and keys is not None and (forced or n_reps >= _INDEX_MIN_REPS):
                done = chunk_index.match(q, keys[start:stop], rep_words, t, found, found_d, forced=forced)
            if not done:
                _brute_match(q, qg, rep_words[:n_reps], rep_groups[:n_reps], t, found, found_d)
        pending = np.flatnonzero(found < 0)
        new_local = pending
        if pending.size:
            is_rep, first_rep, d_rep = _greedy_within(q[pending], qg[pending], t)
            order = np.cumsum(is_rep) - 1  # creation order among the block's new representatives
            found[pending] = n_reps + np.where(is_rep, order, order[np.maximum(first_rep, 0)])
            found_d[pending] = np.where(is_rep, 0, d_rep)
            new_local = pending[is_rep]
        rep_of[start:stop] = found
        dist[start:stop] = found_d
        count = int(new_local.size)
        if count:
            rep_words[n_reps : n_reps + count] = q[new_local]
            rep_groups[n_reps : n_reps + count] = qg[new_local]
            rep_index[n_reps : n_reps + count] = start + new_local
            if chunk_index is not None and keys is not None:
                chunk_index.add(keys[start + new_local], np.arange(n_reps, n_reps + count))
            n_reps += count
        start = stop
    return rep_of, dist, rep_index[:n_reps]


def _greedy_within(q: np.ndarray, qg: np.ndarray, t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The greedy rule among ``q`` alone (in order): which become representatives, and for the others
    the index of the first representative within ``t`` and the distance to it.

    Decided in rounds over the block's pairwise matrix: a screen whose earlier neighbours are all
    non-representatives is a representative; one with a representative earlier neighbour is not.
    The earliest undecided screen is always decided, so the rounds end (usually after two or three)."""
    p = q.shape[0]
    d = hamming_rows(q[:, None, :], q[None, :, :])
    idx = np.arange(p)
    earlier = (d <= t) & (qg[:, None] == qg[None, :]) & (idx[:, None] > idx[None, :])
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


def _brute_match(
    q: np.ndarray,
    qg: np.ndarray,
    reps: np.ndarray,
    rep_groups: np.ndarray,
    t: int,
    found: np.ndarray,
    found_d: np.ndarray,
) -> None:
    """Earliest same-group representative within ``t`` for every query (−1 stays where none is)."""
    nwords = q.shape[1]
    step = max(1, _BRUTE_WORDS // max(1, q.shape[0] * nwords))
    for r0 in range(0, reps.shape[0], step):
        pending = np.flatnonzero(found < 0)
        if not pending.size:
            return
        d = hamming_rows(q[pending][:, None, :], reps[None, r0 : r0 + step, :])
        ok = (d <= t) & (qg[pending][:, None] == rep_groups[None, r0 : r0 + step])
        has = ok.any(axis=1)
        if has.any():
            first = ok[has].argmax(axis=1)
            rows = pending[has]
            found[rows] = r0 + first
            found_d[rows] = d[has, first]


def _chunk_bounds(nbits: int, t: int) -> np.ndarray | None:
    """Bit offsets of ``m ≥ t + 1`` near-equal chunks of at most ``_MAX_CHUNK_BITS`` bits, or None
    when the chunks would be too small for the index to pay."""
    if t < 0:
        return None
    m = max(t + 1, -(-nbits // _MAX_CHUNK_BITS))
    if m > nbits or nbits // m < _MIN_CHUNK_BITS:
        return None
    return np.linspace(0, nbits, m + 1).round().astype(np.int64)


def _chunk_keys(words: np.ndarray, groups: np.ndarray, nbits: int, t: int) -> np.ndarray | None:
    """``(n, m)`` int64 keys ``chunk number | group | chunk bits``: equal keys = same chunk of the
    same group with the same bits. None when the index does not apply."""
    # The widest chunks the pigeonhole allows (m = t + 1) are the most selective: screens of one app
    # share much of their layout, and narrow chunks would collide between different screens.
    bounds = _chunk_bounds(nbits, t)
    if bounds is None:
        return None
    m = len(bounds) - 1
    group_bits = max(1, int(groups.max()).bit_length()) if groups.size else 1
    chunk_id_bits = max(1, (m - 1).bit_length())
    if chunk_id_bits + group_bits + _MAX_CHUNK_BITS > 63:
        return None
    # Slice each chunk straight out of the uint64 words (bit 0 = the most significant bit of word
    # 0, after the zero padding in front of a hash shorter than its words).
    pad = words.shape[1] * 64 - nbits
    values = np.empty((words.shape[0], m), dtype=np.int64)
    for c in range(m):
        lo, hi = pad + int(bounds[c]), pad + int(bounds[c + 1])
        first, last = lo // 64, (hi - 1) // 64
        if first == last:
            part = words[:, first] >> np.uint64(64 - (hi - 64 * first))
            values[:, c] = (part & np.uint64((1 << (hi - lo)) - 1)).astype(np.int64)
        else:
            low_bits = hi - 64 * last  # bits of the chunk in the second word
            head = words[:, first] & np.uint64((1 << (64 * last - lo)) - 1)
            tail = words[:, last] >> np.uint64(64 - low_bits)
            values[:, c] = ((head << np.uint64(low_bits)) | tail).astype(np.int64)
    chunk_ids = np.arange(m, dtype=np.int64) << (group_bits + _MAX_CHUNK_BITS)
    return values | (groups.astype(np.int64) << _MAX_CHUNK_BITS)[:, None] | chunk_ids[None, :]


class _ChunkIndex:
    """Every representative's chunk keys in one sorted array (with its creation index alongside),
    plus the distinct keys and where each one's run starts."""

    def __init__(self) -> None:
        self.sorted_keys = np.zeros(0, dtype=np.int64)
        self.rep_ids = np.zeros(0, dtype=np.int64)
        self.n_reps = 0
        self._runs()

    def _runs(self) -> None:
        keys = self.sorted_keys
        if keys.size:
            starts = np.flatnonzero(np.concatenate(([True], keys[1:] != keys[:-1])))
        else:
            starts = np.zeros(0, dtype=np.int64)
        self.distinct = keys[starts]
        self.starts = np.append(starts, keys.size)

    def add(self, keys: np.ndarray, ids: np.ndarray) -> None:
        flat = keys.ravel()
        flat_ids = np.repeat(ids, keys.shape[1])
        order = np.argsort(flat, kind="stable")
        new_keys, new_ids = flat[order], flat_ids[order]
        # Merge two sorted arrays: new item i lands after the old ones ≤ it and after new items < i.
        at = np.searchsorted(self.sorted_keys, new_keys, side="right") + np.arange(new_keys.size)
        size = self.sorted_keys.size + new_keys.size
        old_slots = np.ones(size, dtype=bool)
        old_slots[at] = False
        merged_keys = np.empty(size, dtype=np.int64)
        merged_ids = np.empty(size, dtype=np.int64)
        merged_keys[at], merged_ids[at] = new_keys, new_ids
        merged_keys[old_slots], merged_ids[old_slots] = self.sorted_keys, self.rep_ids
        self.sorted_keys, self.rep_ids = merged_keys, merged_ids
        self.n_reps += keys.shape[0]
        self._runs()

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
        b, m = q_keys.shape
        flat = q_keys.ravel()
        # Needles in order make the binary search walk forward (much faster than random order), and
        # the candidate runs then come out in index order too.
        needle_order = np.argsort(flat)
        needles = flat[needle_order]
        pos = np.minimum(np.searchsorted(self.distinct, needles, side="left"), max(self.distinct.size - 1, 0))
        hit = self.distinct[pos] == needles if self.distinct.size else np.zeros(needles.size, dtype=bool)
        pos = pos[hit]
        lo = self.starts[pos]
        cnt = self.starts[pos + 1] - lo
        total = int(cnt.sum())
        if not forced and total * 3 > b * self.n_reps:
            return False
        if total == 0:
            return True
        q_idx = np.repeat(needle_order[hit] // m, cnt)
        r_idx = self.rep_ids[np.repeat(lo - (np.cumsum(cnt) - cnt), cnt) + np.arange(total)]
        d = hamming_rows(q[q_idx], reps[r_idx])
        ok = d <= t
        if not ok.any():
            return True
        sentinel = np.iinfo(np.int64).max
        best = np.full(b, sentinel, dtype=np.int64)
        np.minimum.at(best, q_idx[ok], r_idx[ok])
        rows = np.flatnonzero(best != sentinel)
        found[rows] = best[rows]
        found_d[rows] = hamming_rows(q[rows], reps[best[rows]])
        return True
