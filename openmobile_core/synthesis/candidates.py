"""Which sources a strategy generates from, in a seeded order, capped.

* memory: unique screens with at least ``min_predecessors`` predecessors in the transition graph;
* coupled: the app's exploration sessions (one session's screenshots are the whole context);
* reverse: recorded transitions between two different unique screens, one per distinct
  (from, to, action, label) — the same tap recorded twice is one source.

The order is a shuffle seeded by the run seed, app and strategy (over the sorted ids, so it does not
depend on how the store returned them), and the first ``budget`` are taken: the same run always
picks the same sources, and a larger budget only adds to them.
"""

from __future__ import annotations

import random
from collections import Counter
from collections.abc import Iterable, Sequence

from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.memory import Neighbor
from openmobile_core.store.tasks import TransitionRef


def seeded_order(ids: Iterable[str], run_seed: int, app: str, strategy: str) -> list[str]:
    ordered = sorted(set(ids))
    random.Random(stable_id("synthesis-order", run_seed, app, strategy)).shuffle(ordered)
    return ordered


def pick(ids: Iterable[str], budget: int, run_seed: int, app: str, strategy: str) -> list[str]:
    return seeded_order(ids, run_seed, app, strategy)[: max(0, budget)]


def memory_candidates(
    screen_ids: Sequence[str], neighbors: Sequence[Neighbor], min_predecessors: int
) -> list[str]:
    """Screens with at least ``min_predecessors`` distinct predecessor screens."""
    preds = Counter(
        n.screen_id for n in neighbors if n.direction == "predecessor" and n.neighbor_id != n.screen_id
    )
    return [s for s in screen_ids if preds[s] >= min_predecessors]


def reverse_candidates(transitions: Sequence[TransitionRef]) -> list[str]:
    """The first recorded transition of each distinct (from screen, to screen, action, label)."""
    seen: set[tuple[str, str, str, str]] = set()
    out = []
    for t in transitions:
        key = (t.from_screen_id, t.to_screen_id, t.action_type, t.target_label or "")
        if key not in seen:
            seen.add(key)
            out.append(t.id)
    return out


def split_budget(apps: Sequence[str], per_app: int, per_run: int | None) -> dict[str, int]:
    """Sources per app: ``per_app`` each, and when ``per_run`` is set, that run budget shared evenly
    over ``apps`` (in sorted order the first ones take the remainder), never above ``per_app``."""
    if per_run is None or not apps:
        return dict.fromkeys(apps, per_app)
    ordered = sorted(apps)
    share, rest = divmod(per_run, len(ordered))
    return {a: min(per_app, share + (i < rest)) for i, a in enumerate(ordered)}
