"""Vectorised greedy dedup vs the plain greedy loop on the same synthetic hashes.

Synthetic screens with a realistic duplicate structure: ``apps`` apps; each app has a layout hash
and states whose hashes differ from the layout in ~25% of the bits (so screens of one app are
correlated but far apart); visits follow a Zipf law over states (launch screens are seen all the
time, deep screens once); every observation is its state's hash with a few bits of noise (most 0–4,
some up to 20 — past the threshold, which splits a state like real rendering noise does).

Both implementations run on the same input; the clusters are asserted identical. Above
``--reference-cap`` screens the plain loop runs on a prefix only (its clusters are checked against the
vectorised ones on that prefix) and its full time is extrapolated by the ratio of the comparisons it
would make, counted exactly from the clustering; the output says ESTIMATED.

Two scenarios: all screens in one app (the loop's worst case: every screen is compared against one
growing list of representatives) and the same number over 20 apps with per-app dedup (many small
groups: the plain loop is cheap there and the vectorised path has less to win).

    .venv/bin/python benchmarks/bench_dedup.py                 # 5k, 20k, 100k; both scenarios
    .venv/bin/python benchmarks/bench_dedup.py --sizes 20000 --reference-cap 200000
"""

from __future__ import annotations

import argparse
import random
import time

import numpy as np

from openmobile_core.memory.dedup import (
    Assignment,
    HashedScreen,
    assign_reference,
    assign_vectorised,
    build_clusters,
    normalise,
)

NBITS = 256


def synthetic(n: int, *, apps: int = 20, obs_per_state: float = 6.0, seed: int = 0) -> list[HashedScreen]:
    rng = random.Random(seed)
    nprng = np.random.default_rng(seed)
    states_per_app = max(5, int(n / apps / obs_per_state))
    tables = []
    for _ in range(apps):
        layout = rng.getrandbits(NBITS)
        states = []
        for _ in range(states_per_app):
            mask = 0
            for b in rng.sample(range(NBITS), NBITS // 4):
                mask |= 1 << b
            states.append(layout ^ mask)
        tables.append(states)
    # Zipf-like popularity of states within an app.
    weights = 1.0 / np.arange(1, states_per_app + 1) ** 0.9
    weights /= weights.sum()
    app_of = nprng.integers(0, apps, size=n)
    state_of = nprng.choice(states_per_app, size=n, p=weights)
    noise = nprng.choice(
        [0, 1, 2, 3, 4, 6, 8, 10, 14, 20],
        size=n,
        p=[0.5, 0.12, 0.1, 0.07, 0.06, 0.05, 0.04, 0.03, 0.02, 0.01],
    )
    out = []
    for i in range(n):
        value = tables[app_of[i]][state_of[i]]
        for b in rng.sample(range(NBITS), int(noise[i])):
            value ^= 1 << b
        out.append(HashedScreen(f"o{i}", f"app{app_of[i]}", f"{value:064x}"))
    return out


def timed(fn, *args, **kwargs):
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t


def best_of(repeats, fn, *args, **kwargs):
    out, best = None, float("inf")
    for _ in range(repeats):
        out, t = timed(fn, *args, **kwargs)
        best = min(best, t)
    return out, best


def _same(a: Assignment, b: Assignment) -> bool:
    return all(
        np.array_equal(x, y)
        for x, y in ((a.rep_pos, b.rep_pos), (a.distance, b.distance), (a.ordinal, b.ordinal))
    )


SCENARIOS = {
    # name: (apps, per_app)
    "one-app": (1, True),  # one big app (or a global dedup): the greedy loop's worst case
    "20-apps": (20, True),  # the same screens over 20 apps, per-app dedup: many small groups
}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--sizes", type=int, nargs="+", default=[5_000, 20_000, 100_000])
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=list(SCENARIOS))
    parser.add_argument(
        "--reference-cap", type=int, default=20_000, help="largest n the plain loop runs on in full"
    )
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(
        "Clustering core: HashedScreen list → assignment arrays, for both; both then share the same\n"
        f"cluster-record construction (timed separately). Best of {2 * args.repeats + 1} (vectorised) and\n"
        f"{args.repeats} (plain loop, once above 20k). Threshold 0.95, 256 bits.\n"
    )
    print(
        f"{'scenario':>9} {'n':>7} {'clusters':>8} {'vector s':>9} {'no-index s':>10} {'plain s':>9} "
        f"{'speed-up':>9} {'records s':>9}  note"
    )
    for name in args.scenarios:
        apps, per_app = SCENARIOS[name]
        kw = {"threshold": 0.95, "hash_size": 16, "per_app": per_app}
        for n in args.sizes:
            screens = normalise(synthetic(n, apps=apps))
            fast, t_fast = best_of(2 * args.repeats + 1, assign_vectorised, screens, **kw)
            brute, t_brute = best_of(args.repeats, assign_vectorised, screens, index=False, **kw)
            assert _same(fast, brute)
            clusters, t_records = timed(build_clusters, screens, fast, 256)
            if n <= args.reference_cap:
                ref, t_ref = best_of(args.repeats if n <= 20_000 else 1, assign_reference, screens, **kw)
                assert _same(ref, fast), "vectorised clusters differ from the plain loop"
                note = "same clusters as the plain loop"
            else:
                # Greedy is prefix-stable: the plain loop on a prefix must agree with the vectorised
                # result restricted to it; its time scales with the comparisons it makes (counted).
                m = args.reference_cap
                prefix = screens[:m]
                ref, t_ref_m = best_of(1, assign_reference, prefix, **kw)
                assert _same(ref, assign_vectorised(prefix, **kw))
                assert np.array_equal(ref.rep_pos, fast.rep_pos[:m])
                ratio = _comparisons(screens, fast, per_app) / _comparisons(prefix, ref, per_app)
                t_ref = t_ref_m * ratio
                note = f"plain loop ESTIMATED: {t_ref_m:.2f}s on the first {m} x {ratio:.1f} (ratio of comparisons)"
            print(
                f"{name:>9} {n:>7} {len(clusters):>8} {t_fast:>9.3f} {t_brute:>10.3f} {t_ref:>9.3f} "
                f"{t_ref / t_fast:>8.1f}x {t_records:>9.3f}  {note}"
            )


def _comparisons(screens: list[HashedScreen], assigned: Assignment, per_app: bool) -> int:
    """How many hash comparisons the plain loop makes for this clustering: a screen that joins
    representative #k compares k+1 times, a new representative compares against all before it."""
    total = 0
    reps_so_far: dict[str, int] = {}
    rep_pos = assigned.rep_pos.tolist()
    ordinal = assigned.ordinal.tolist()
    for pos, screen in enumerate(screens):
        group = screen.app if per_app else ""
        rp = rep_pos[pos]
        if rp == pos:
            total += reps_so_far.get(group, 0)
            reps_so_far[group] = reps_so_far.get(group, 0) + 1
        else:
            total += ordinal[rp] + 1
    return total


if __name__ == "__main__":
    main()
